"""Typed values carried by HSES answers: the project's vocabulary (PROTOCOL.md §4, §5).

Each value knows its wire payload: ``encode()`` gives the bytes a controller sends, and the
``decode(data, encoding)`` classmethod parses them. Wrong-sized data raises ProtocolError.

The values live in one module per answer family (``status``, ``alarms``, ``job``, ``axes``,
``positions``, ``system``); every one is importable from here too, its module loaded when the
name is first used (PEP 562): a frozen dataclass costs about a millisecond to create, and
``hses-tui status`` needs one of them (issue 14, start-up).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from .errors import ProtocolError

_MODULE_OF = {
    "Cycle": "status", "Mode": "status", "Status": "status",
    "AlarmCategory": "alarms", "Alarm": "alarms",
    "JobInfo": "job",
    "ControlGroup": "axes", "AxisConfig": "axes", "AxisValues": "axes",
    "Frame": "positions", "Figure": "positions", "Position": "positions", "BasePosition": "positions",
    "ManagementTime": "system", "SystemInfo": "system", "RegenPower": "system",
    "ConverterTemperature": "system",
}

__all__ = sorted(_MODULE_OF)


def _need(data: bytes, size: int, what: str, *, at_least: int | None = None) -> bytes:
    if type(data) is not bytes:
        data = bytes(data)
    low = size if at_least is None else at_least
    if not low <= len(data) <= size:
        want = f"{size}" if at_least is None else f"{at_least}-{size}"
        raise ProtocolError(f"{what}: expected {want} bytes of data, got {len(data)}")
    return data


def __getattr__(name: str) -> Any:
    module = _MODULE_OF.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__package__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return [*__all__, "_need"]


if TYPE_CHECKING:
    from .alarms import Alarm, AlarmCategory
    from .axes import AxisConfig, AxisValues, ControlGroup
    from .job import JobInfo
    from .positions import BasePosition, Figure, Frame, Position
    from .status import Cycle, Mode, Status
    from .system import ConverterTemperature, ManagementTime, RegenPower, SystemInfo
