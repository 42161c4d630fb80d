"""``--host H`` or ``--host H:PORT``: one place that splits them (the monitor, the fleet view and
the exporter), importing nothing heavy (``status`` loads no asyncio)."""

from __future__ import annotations

from .exits import UsageError


def split_host(text: str) -> tuple[str, int | None]:
    """``H`` or ``H:PORT`` (``[v6]:PORT``); a bare IPv6 address keeps its colons."""
    if text.startswith("["):
        host, _, rest = text[1:].partition("]")
        port = rest[1:] if rest.startswith(":") else ""
    elif text.count(":") == 1:
        host, _, port = text.partition(":")
    else:
        host, port = text, ""
    if port and (not port.isdigit() or not 1 <= int(port) <= 65535):
        raise UsageError(f"--host {text!r}: the port after ':' must be 1-65535")
    return host.strip(), int(port) if port else None
