"""Commands that change what the robot does (PROTOCOL.md §5.14-§5.19, §5.22, §5.23). All are Kind.CONTROL."""

from __future__ import annotations

import re
import struct
from dataclasses import dataclass, field
from enum import IntEnum
from typing import Sequence

from .errors import InvalidRequest
from .framing import Service
from .operation import Kind, Operation, no_data
from .positions import Figure, Frame
from .status import Cycle
from .text import DEFAULT_ENCODING, Text, check_encoding


def _control(command: int, instance: int, payload: bytes, label: str, attribute: int = 1,
             service: int = Service.SET_SINGLE) -> Operation[None]:
    return Operation(command, instance, attribute, service, payload, Kind.CONTROL, label, no_data)


def _one(value: int) -> bytes:
    return struct.pack("<I", value)


def alarm_reset() -> Operation[None]:
    """0x82 instance 1: RESET (clears alarms whose cause is gone)."""
    return _control(0x82, 1, _one(1), "alarm RESET")


def error_cancel() -> Operation[None]:
    """0x82 instance 2: error CANCEL."""
    return _control(0x82, 2, _one(1), "error CANCEL")


def _on_off(on: bool) -> bytes:
    return _one(1 if on else 2)


def set_hold(on: bool) -> Operation[None]:
    """0x83 instance 1: HOLD ON stops the job; HOLD OFF releases it (does not restart)."""
    return _control(0x83, 1, _on_off(on), f"HOLD {'ON' if on else 'OFF'}")


def set_servo(on: bool) -> Operation[None]:
    """0x83 instance 2: servo power ON / OFF."""
    return _control(0x83, 2, _on_off(on), f"servo {'ON' if on else 'OFF'}")


def set_hlock(on: bool) -> Operation[None]:
    """0x83 instance 3: HLOCK (interlock of pendant and I/O operation)."""
    return _control(0x83, 3, _on_off(on), f"HLOCK {'ON' if on else 'OFF'}")


def set_servo_raw(value: int) -> Operation[None]:
    """0x83 instance 2 with an arbitrary data word: for tests of the controller's 0x1010 answer."""
    return _control(0x83, 2, _one(value), f"servo power value {value}")


def set_cycle(cycle: Cycle) -> Operation[None]:
    """0x84: STEP / 1 CYCLE / AUTO."""
    try:
        cycle = Cycle(cycle)
    except ValueError:
        raise InvalidRequest("cycle is STEP (1), 1 CYCLE (2) or AUTO (3)") from None
    return _control(0x84, 2, _one(cycle.value), f"cycle {cycle.label}")


MESSAGE_BYTES = 30  # half-width characters the pendant shows (§5.17)


def show_message(text: str, encoding: str = DEFAULT_ENCODING) -> Operation[None]:
    """0x85: a message on the pendant, sent as a 32-byte NUL-padded field (fs100, yrcom)."""
    raw = Text.of(text, check_encoding(encoding))
    if len(raw.raw) > MESSAGE_BYTES:
        raise InvalidRequest(f"the pendant shows at most {MESSAGE_BYTES} bytes; this message is {len(raw.raw)}")
    return _control(0x85, 1, raw.field(32), f"pendant message {text!r}")


def start_job() -> Operation[None]:
    """0x86: START the selected job (needs PLAY, remote, servo ON, no alarm, no hold)."""
    return _control(0x86, 1, _one(1), "job START")


_JOB_NAME_BAD = re.compile(r"[\x00-\x1f\\/:*?\"<>|]")


def select_job(name: str, line: int = 0, task: int | None = None,
               encoding: str = DEFAULT_ENCODING) -> Operation[None]:
    """0x87: select the executing job (or the master job of ``task``). Name without ".JBI" (§5.19)."""
    name = name.strip()
    if not name:
        raise InvalidRequest("give a job name")
    if name.upper().endswith(".JBI"):
        raise InvalidRequest("give the job name without .JBI (the controller rejects the extension)")
    if _JOB_NAME_BAD.search(name):
        raise InvalidRequest(f"{name!r} has characters a job name cannot have")
    if not 0 <= line <= 9999:
        raise InvalidRequest("job lines are 0-9999")
    if task is not None and not 0 <= task <= 15:
        raise InvalidRequest("tasks are 0-15")
    instance = 1 if task is None else 10 + task
    payload = Text.of(name, check_encoding(encoding)).field(32) + _one(line)
    # Attribute 0 and service 0x02 only: anything else is refused with A002 on real hardware (§5.19).
    return _control(0x87, instance, payload, f"select job {name}", attribute=0, service=Service.SET_ALL)


class MoveKind(IntEnum):
    """Instances of 0x8A (cartesian) / 0x8B (pulse)."""

    LINK_ABSOLUTE = 1
    STRAIGHT_ABSOLUTE = 2
    STRAIGHT_INCREMENTAL = 3  # 0x8A only


class SpeedClass(IntEnum):
    PERCENT = 0  # 0.01 % (link moves)
    V = 1  # 0.1 mm/s
    VR = 2  # 0.1 deg/s


# Move commands number the coordinate the other way round from position records (§4.2 trap).
_MOVE_COORDINATE = {Frame.BASE: 16, Frame.ROBOT: 17, Frame.USER: 18, Frame.TOOL: 19}


def _words(values: Sequence[int], n: int, what: str) -> tuple[int, ...]:
    values = tuple(int(v) for v in values)
    if len(values) > n:
        raise InvalidRequest(f"{what}: at most {n} values")
    return values + (0,) * (n - len(values))


@dataclass(frozen=True)
class Speed:
    """Move speed: class and raw value (0.01 % / 0.1 mm/s / 0.1 deg/s)."""

    speed_class: SpeedClass
    raw: int

    def __post_init__(self) -> None:
        if self.raw <= 0:
            raise InvalidRequest("a move needs a speed above 0")
        if self.speed_class is SpeedClass.PERCENT and self.raw > 10000:
            raise InvalidRequest("link speed is at most 100 %")


@dataclass(frozen=True)
class CartesianTarget:
    """Target of a cartesian move: X Y Z in µm, Rx Ry Rz in 0.0001 deg."""

    xyz_um: tuple[int, int, int]
    rxyz: tuple[int, int, int]
    frame: Frame = Frame.BASE
    figure: Figure = Figure(0)
    extended_figure: int = 0
    tool: int = 0
    user_frame: int = 0
    base_axes: tuple[int, ...] = field(default=())
    station_axes: tuple[int, ...] = field(default=())


def move_cartesian(kind: MoveKind, target: CartesianTarget, speed: Speed, robot_group: int = 1,
                   station_group: int = 0) -> Operation[None]:
    """0x8A: move the robot to a cartesian target. Robot and station cannot move in one command (B008)."""
    if robot_group and station_group:
        raise InvalidRequest("a robot and a station cannot be moved in one command")
    if target.frame not in _MOVE_COORDINATE:
        raise InvalidRequest("cartesian moves use the base, robot, user or tool frame")
    if not 0 <= target.tool <= 63:
        raise InvalidRequest("tool numbers are 0-63")
    words = (robot_group, station_group, speed.speed_class, speed.raw, _MOVE_COORDINATE[target.frame],
             *_words(target.xyz_um, 3, "X Y Z"), *_words(target.rxyz, 3, "Rx Ry Rz"), 0, 0,
             int(target.figure), target.extended_figure, target.tool, target.user_frame,
             *_words(target.base_axes, 3, "base axes"), *_words(target.station_axes, 6, "station axes"))
    return _control(0x8A, MoveKind(kind), struct.pack("<26i", *words), f"move {MoveKind(kind).name.lower()}",
                    service=Service.SET_ALL)


def move_pulse(kind: MoveKind, axes: Sequence[int], speed: Speed, robot_group: int = 1, station_group: int = 0,
               tool: int = 0, base_axes: Sequence[int] = (), station_axes: Sequence[int] = ()) -> Operation[None]:
    """0x8B: move to pulse positions (link or straight, absolute only)."""
    if MoveKind(kind) is MoveKind.STRAIGHT_INCREMENTAL:
        raise InvalidRequest("pulse moves are absolute only")
    if robot_group and station_group:
        raise InvalidRequest("a robot and a station cannot be moved in one command")
    words = (robot_group, station_group, speed.speed_class, speed.raw, *_words(axes, 8, "robot axes"), tool,
             *_words(base_axes, 3, "base axes"), *_words(station_axes, 6, "station axes"))
    return _control(0x8B, MoveKind(kind), struct.pack("<22i", *words), f"pulse move {MoveKind(kind).name.lower()}",
                    service=Service.SET_ALL)
