"""Sans-IO HSES codec: bytes <-> typed values. No sockets, no asyncio, no clock.

Build an :class:`Operation` with a builder (``read_status()``, ``write_variable(VarType.B, 5, 3)``),
turn it into bytes with ``op.request(request_id).encode()``, and read the answer with
``op.result(decode_answer(datagram))``. File transfers are built from the packets in ``files``.

Every name below is importable from here, but a submodule is loaded when one of its names is
first used (PEP 562): ``hses-tui status`` needs framing and monitoring, not the file packets, the
motion commands or the variable table, and a frozen dataclass costs about a millisecond to create
(issue 14, start-up).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

_EXPORTS: dict[str, tuple[str, ...]] = {
    "codes": (),
    "control": ("CartesianTarget", "MoveKind", "Speed", "SpeedClass", "alarm_reset", "error_cancel",
                "move_cartesian", "move_pulse", "select_job", "set_cycle", "set_hlock", "set_hold",
                "set_servo", "set_servo_raw", "show_message", "start_job"),
    "data": ("plan_plural_reads", "read_plural", "read_variable", "write_plural", "write_variable"),
    "errors": ("ControllerError", "HSESError", "InvalidRequest", "ProtocolError", "UnknownStatus"),
    "files": ("MAX_NAME", "build_file_list", "check_file_name", "check_pattern", "controller_ack",
              "controller_data", "controller_error", "encode_name", "file_ack", "file_data",
              "file_request", "parse_file_list", "split_blocks"),
    "framing": ("HEADER_SIZE", "LAST_BLOCK", "MAX_DATA", "AnswerPacket", "Division", "RequestPacket",
                "Service", "decode_answer", "decode_request"),
    "monitoring": ("MANAGEMENT_TIMES", "SYSTEM_INFOS", "read_alarm", "read_alarm_code", "read_alarm_detail",
                   "read_alarm_history", "read_alarm_history_detail", "read_axis_config",
                   "read_converter_temperature", "read_encoder_temperature", "read_job",
                   "read_management_time", "read_position", "read_position_error", "read_regen_power",
                   "read_status", "read_status_word", "read_system_info", "read_torque"),
    "operation": ("Kind", "Operation"),
    "encoding": ("DEFAULT_ENCODING",),
    "text": ("Shown", "Text", "shown"),
    "status": ("Cycle", "Mode", "Status"),
    "alarms": ("Alarm", "AlarmCategory"),
    "job": ("JobInfo",),
    "axes": ("AxisConfig", "AxisValues", "ControlGroup"),
    "positions": ("BasePosition", "Figure", "Frame", "Position"),
    "system": ("ConverterTemperature", "ManagementTime", "RegenPower", "SystemInfo"),
    "values": (),  # the values' modules above, all importable from there too
    "variables": ("IO_AREAS", "Address", "IOArea", "VarType", "io_area_of", "io_areas", "io_signals",
                  "io_table_known", "parse_address", "parse_range", "remote_select_signal"),
}
_MODULE_OF = {name: module for module, names in _EXPORTS.items() for name in names}

__all__ = sorted([*_EXPORTS, *_MODULE_OF])


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:  # a submodule itself (P.codes); importing it binds it here
        return importlib.import_module(f"{__name__}.{name}")
    module = _MODULE_OF.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value  # the next lookup is a plain module attribute
    return value


def __dir__() -> list[str]:
    return __all__


if TYPE_CHECKING:  # what a type checker or an editor should see (the same names, eagerly)
    from . import codes, control, data, encoding, errors, files, framing, monitoring, operation, text, variables
    from .control import (CartesianTarget, MoveKind, Speed, SpeedClass, alarm_reset, error_cancel,
                          move_cartesian, move_pulse, select_job, set_cycle, set_hlock, set_hold,
                          set_servo, set_servo_raw, show_message, start_job)
    from .data import plan_plural_reads, read_plural, read_variable, write_plural, write_variable
    from .errors import ControllerError, HSESError, InvalidRequest, ProtocolError, UnknownStatus
    from .files import (MAX_NAME, build_file_list, check_file_name, check_pattern, controller_ack,
                        controller_data, controller_error, encode_name, file_ack, file_data, file_request,
                        parse_file_list, split_blocks)
    from .framing import (HEADER_SIZE, LAST_BLOCK, MAX_DATA, AnswerPacket, Division, RequestPacket, Service,
                          decode_answer, decode_request)
    from .monitoring import (MANAGEMENT_TIMES, SYSTEM_INFOS, read_alarm, read_alarm_code, read_alarm_detail,
                             read_alarm_history, read_alarm_history_detail, read_axis_config,
                             read_converter_temperature, read_encoder_temperature, read_job,
                             read_management_time, read_position, read_position_error, read_regen_power,
                             read_status, read_status_word, read_system_info, read_torque)
    from .operation import Kind, Operation
    from .encoding import DEFAULT_ENCODING
    from .text import Shown, Text, shown
    from . import values
    from .alarms import Alarm, AlarmCategory
    from .axes import AxisConfig, AxisValues, ControlGroup
    from .job import JobInfo
    from .positions import BasePosition, Figure, Frame, Position
    from .status import Cycle, Mode, Status
    from .system import ConverterTemperature, ManagementTime, RegenPower, SystemInfo
    from .variables import (IO_AREAS, Address, IOArea, VarType, io_area_of, io_areas, io_signals,
                            io_table_known, parse_address, parse_range, remote_select_signal)
