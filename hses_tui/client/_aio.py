"""``asyncio``, imported when first used.

The blocking driver (blocking.py: the CLI's robot-port commands, scripts) shares this package's
modules with the asyncio client but never runs an event loop; importing asyncio (with ssl,
concurrent.futures and logging) was a fifth of ``hses-tui status``'s start-up (issue 14). The
modules say ``from ._aio import asyncio`` and use it as the module; the first attribute looked up
imports the real one. Hot paths never look it up per request.
"""

from __future__ import annotations

import importlib
from typing import Any

__all__ = ["asyncio", "Later"]


class _Asyncio:
    __slots__ = ()

    def __getattr__(self, name: str) -> Any:
        import asyncio

        return getattr(asyncio, name)

    def __repr__(self) -> str:
        return "<asyncio, imported when first used>"


asyncio: Any = _Asyncio()


class Later:
    """Any module, imported when one of its attributes is first looked up: the client's file
    transfers and model detection, which ``hses-tui status`` does not use (issue 14).

    ``namespace`` and ``as_name``: the global that holds this stand-in (``globals()``, its name),
    given the module itself once imported, so that later lookups are plain attribute lookups, not
    a call of ``__getattr__`` each (a small file's transfer looks its function up every time)."""

    __slots__ = ("_name", "_module", "_namespace", "_as_name")

    def __init__(self, name: str, namespace: "dict[str, Any] | None" = None,
                 as_name: str = "") -> None:
        self._name = name
        self._module: Any = None
        self._namespace = namespace
        self._as_name = as_name

    def __getattr__(self, attribute: str) -> Any:  # only for names not in __slots__
        module = self._module
        if module is None:
            module = self._module = importlib.import_module(self._name)
            if self._namespace is not None and self._namespace.get(self._as_name) is self:
                self._namespace[self._as_name] = module
        return getattr(module, attribute)

    def __repr__(self) -> str:
        return f"<{self._name}, imported when first used>"
