"""Read-only robot-control commands: status, alarms, job, axes, positions, system data (PROTOCOL.md §5)."""

from __future__ import annotations

import struct
from functools import lru_cache, partial, wraps
from typing import TYPE_CHECKING

from .encoding import DEFAULT_ENCODING, check_encoding
from .errors import InvalidRequest
from .framing import Service
from .operation import Kind, Operation
from . import values  # each value's module loaded when a builder first needs it (values.py)
from .status import Status
from .values import _need

if TYPE_CHECKING:
    from .alarms import Alarm, AlarmCategory
    from .axes import AxisConfig, AxisValues, ControlGroup
    from .job import JobInfo
    from .positions import Position
    from .system import ConverterTemperature, ManagementTime, RegenPower, SystemInfo


def _reused(builder):
    """Hand out one Operation per distinct argument list: an Operation is immutable, and the
    dashboard asks for the same few reads ten times a second (bench/codec.py: building a read
    costs more than encoding it). Unhashable arguments simply bypass the cache."""
    cached = lru_cache(maxsize=256, typed=True)(builder)

    @wraps(builder)
    def build(*args, **kwargs):
        try:
            return cached(*args, **kwargs)
        except TypeError:
            return builder(*args, **kwargs)

    return build


def _read(command: int, instance: int, label: str, decode, attribute: int = 0,
          service: int = Service.GET_ALL) -> Operation:
    return Operation(command, instance, attribute, service, b"", Kind.READ, label, decode)


@_reused
def read_status() -> Operation[Status]:
    """0x72: the two status words (mode, cycle, running, holds, alarm, servo)."""
    return _read(0x72, 1, "read status", Status.decode)


def read_status_word(word: int) -> Operation[int]:
    """0x72 single element: Data 1 (``word=1``) or Data 2 (``word=2``) alone."""
    if word not in (1, 2):
        raise InvalidRequest("status has Data 1 and Data 2 only")
    return _read(0x72, 1, f"read status Data {word}", _uint32, word, Service.GET_SINGLE)


def _uint32(data: bytes) -> int:
    return struct.unpack("<I", _need(data, 4, "one element"))[0]


def _slot(slot: int) -> int:
    if not 1 <= slot <= 4:
        raise InvalidRequest("active alarm slots are 1-4 (1 = latest)")
    return slot


def _history_instance(category: AlarmCategory, entry: int) -> int:
    if not 1 <= entry <= 100:
        raise InvalidRequest("alarm history entries are 1-100 (1 = most recent)")
    return values.AlarmCategory(category).value + entry


@_reused
def read_alarm(slot: int, encoding: str = DEFAULT_ENCODING) -> Operation[Alarm]:
    """0x70: active alarm ``slot`` (1 = latest of the four the pendant shows); code 0 = empty slot."""
    return _read(0x70, _slot(slot), f"read alarm {slot}",
                 partial(values.Alarm.decode, encoding=check_encoding(encoding)))


@_reused
def read_alarm_code(slot: int) -> Operation[int]:
    """0x70 single element (attribute 1): the alarm code of ``slot`` alone."""
    return _read(0x70, _slot(slot), f"read alarm {slot} code", _uint32, 1, Service.GET_SINGLE)


def read_alarm_history(category: AlarmCategory, entry: int, encoding: str = DEFAULT_ENCODING) -> Operation[Alarm]:
    """0x71: alarm history ``entry`` (1 = most recent) of ``category``."""
    instance = _history_instance(category, entry)
    return _read(0x71, instance, f"read alarm history {values.AlarmCategory(category).label} {entry}",
                 partial(values.Alarm.decode, encoding=check_encoding(encoding)))


def read_alarm_detail(slot: int, encoding: str = DEFAULT_ENCODING) -> Operation[Alarm]:
    """0x30A: active alarm with its sub-code strings (e.g. ``[SV#1]``)."""
    return _read(0x30A, _slot(slot), f"read alarm {slot} detail",
                 partial(values.Alarm.decode, encoding=check_encoding(encoding)))


def read_alarm_history_detail(category: AlarmCategory, entry: int,
                              encoding: str = DEFAULT_ENCODING) -> Operation[Alarm]:
    """0x30B: alarm history entry with its sub-code strings."""
    instance = _history_instance(category, entry)
    return _read(0x30B, instance, f"read alarm history {values.AlarmCategory(category).label} {entry} detail",
                 partial(values.Alarm.decode, encoding=check_encoding(encoding)))


@_reused
def read_job(task: int = 0, encoding: str = DEFAULT_ENCODING) -> Operation[JobInfo]:
    """0x73: executing job of ``task`` (0 = master task, 1.. = sub tasks)."""
    if not 0 <= task <= 15:
        raise InvalidRequest("tasks are 0 (master) to 15")
    label = "read executing job" + (f" (sub task {task})" if task else "")
    return _read(0x73, task + 1, label, partial(values.JobInfo.decode, encoding=check_encoding(encoding)))


@_reused
def read_axis_config(group: "str | ControlGroup" = "R1", cartesian: bool = False) -> Operation[AxisConfig]:
    """0x74: axis names of a control group (pulse: S L U R B T ...; cartesian: X Y Z Rx Ry Rz)."""
    g = values.ControlGroup.parse(group)
    instance = g.cartesian_instance if cartesian else g.pulse_instance
    return _read(0x74, instance, f"read axis configuration {g}", values.AxisConfig.decode)


@_reused
def read_position(group: "str | ControlGroup" = "R1", cartesian: bool = False) -> Operation[Position]:
    """0x75: current position, in pulses or cartesian (base frame only, §5.6)."""
    g = values.ControlGroup.parse(group)
    if cartesian and g.kind != "R":
        raise InvalidRequest("only robots (R1-R8) have a cartesian current position")
    instance = g.cartesian_instance if cartesian else g.pulse_instance
    frame = "cartesian" if cartesian else "pulse"
    return _read(0x75, instance, f"read {g} {frame} position", values.Position.decode)


@_reused
def read_position_error(group: "str | ControlGroup" = "R1") -> Operation[AxisValues]:
    """0x76: following error per axis, pulses."""
    g = values.ControlGroup.parse(group)
    return _read(0x76, g.pulse_instance, f"read {g} position error", values.AxisValues.decode)


@_reused
def read_torque(group: "str | ControlGroup" = "R1") -> Operation[AxisValues]:
    """0x77: torque per axis, % of rated torque (signed)."""
    g = values.ControlGroup.parse(group)
    return _read(0x77, g.pulse_instance, f"read {g} torque", values.AxisValues.decode)


#: Management-time instances (0x88, §5.20) with their pendant names.
MANAGEMENT_TIMES: dict[int, str] = {
    1: "control power ON", 10: "servo power ON (total)", 110: "playback (total)", 210: "moving (total)",
    **{10 + n: f"servo power ON R{n}" for n in range(1, 9)},
    **{110 + n: f"playback R{n}" for n in range(1, 9)},
    **{210 + n: f"moving R{n}" for n in range(1, 9)},
    **{20 + n: f"servo power ON S{n}" for n in range(1, 25)},
    **{120 + n: f"playback S{n}" for n in range(1, 25)},
    **{220 + n: f"moving S{n}" for n in range(1, 25)},
    **{300 + n: f"operation time (application {n})" for n in range(1, 9)},
}


def read_management_time(instance: int, encoding: str = DEFAULT_ENCODING) -> Operation[ManagementTime]:
    """0x88: an hour meter (instance per MANAGEMENT_TIMES)."""
    if instance not in MANAGEMENT_TIMES:
        raise InvalidRequest(f"{instance} is not a management-time instance")
    return _read(0x88, instance, f"read management time: {MANAGEMENT_TIMES[instance]}",
                 partial(values.ManagementTime.decode, encoding=check_encoding(encoding)))


#: System-information instances (0x89, §5.21).
SYSTEM_INFOS: dict[int, str] = {
    **{10 + n: f"R{n} type" for n in range(1, 9)},
    **{20 + n: f"S{n} type" for n in range(1, 25)},
    **{100 + n: f"application {n}" for n in range(1, 9)},
}


def read_system_info(instance: int = 11, encoding: str = DEFAULT_ENCODING) -> Operation[SystemInfo]:
    """0x89: software version, model / application, parameter version."""
    if instance not in SYSTEM_INFOS:
        raise InvalidRequest(f"{instance} is not a system-information instance (11-18, 21-44, 101-108)")
    return _read(0x89, instance, f"read system information: {SYSTEM_INFOS[instance]}",
                 partial(values.SystemInfo.decode, encoding=check_encoding(encoding)))


def read_encoder_temperature(group: "str | ControlGroup" = "R1", single: bool = False) -> Operation[AxisValues]:
    """0x0411 (YRC1000 family): encoder temperature per axis, °C. Both services are accepted (§2)."""
    g = values.ControlGroup.parse(group)
    service = Service.GET_SINGLE if single else Service.GET_ALL
    decode = values.AxisValues.decode_single if single else values.AxisValues.decode  # one element or all (§5.25)
    return _read(0x0411, g.pulse_instance, f"read {g} encoder temperature", decode, 1, service)


def read_regen_power() -> Operation[RegenPower]:
    """0x0412 (YRC1000 YAS4.90+): regenerative power per servo board."""
    return _read(0x0412, 1, "read regenerative power", values.RegenPower.decode, 1)


def read_converter_temperature(board: int = 1, single: bool = False) -> Operation[ConverterTemperature]:
    """0x0413 (YRC1000 family): converter temperature of servo board ``board``, °C."""
    if not 1 <= board <= 8:
        raise InvalidRequest("servo boards are 1-8")
    service = Service.GET_SINGLE if single else Service.GET_ALL
    decode = values.ConverterTemperature.decode_single if single else values.ConverterTemperature.decode
    return _read(0x0413, board, f"read converter temperature (board {board})", decode, 1, service)
