"""asyncio UDP client for HSES controllers (robot port 10040, file port 10041).

    from hses_tui.client import HSESClient, ClientConfig, Permissions

    async with HSESClient(ClientConfig("192.168.10.31"), Permissions(writes=False)) as client:
        status = await client.read_status()             # every robot command goes through
        values = await client.read_range("D", 0, 100)   # client.execute(op) underneath
        info = await client.detect()                    # model, S width, axes, options
        await client.download("MASTER.JBI", "backups/") # atomic, never a partial file

Modules: ``transport`` (socket, request ids, answer matching), ``link`` (ONLINE / TIMING OUT /
OFFLINE and counters), ``client`` (execute and the conveniences), ``files`` and ``blocks``
(file transfers), ``detect`` (what controller this is), ``errors``.
Imports the protocol package and the standard library only (tests/test_import_hygiene.py).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

# Each name's module, loaded when the name is first used (PEP 562): ``hses-tui status`` runs on
# the blocking driver and needs neither the file transfers nor the model detection (issue 14).
_MODULE_OF = {
    "HSESClient": "client", "ClientConfig": "client", "Permissions": "client",
    "ControllerInfo": "detect", "FileListing": "files", "LinkState": "link", "LinkStats": "link",
    **{name: "errors" for name in ("LocalFileError", "NoAnswer", "NotPermitted", "OutcomeUnknown",
                                   "RepeatedBlockRefused", "TransferCancelled", "TransferError",
                                   "TransferTooLarge", "Unreachable")},
}

__all__ = [
    "HSESClient", "ClientConfig", "Permissions", "LinkState", "LinkStats", "Unreachable",
    "OutcomeUnknown", "NotPermitted", "TransferError", "LocalFileError", "NoAnswer",
    "ControllerInfo", "FileListing", "TransferTooLarge", "TransferCancelled",
    "RepeatedBlockRefused",
]


def __getattr__(name: str) -> Any:
    module = _MODULE_OF.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)


if TYPE_CHECKING:
    from .client import ClientConfig, HSESClient, Permissions
    from .detect import ControllerInfo
    from .errors import (LocalFileError, NoAnswer, NotPermitted, OutcomeUnknown, RepeatedBlockRefused,
                         TransferCancelled, TransferError, TransferTooLarge, Unreachable)
    from .files import FileListing
    from .link import LinkState, LinkStats
