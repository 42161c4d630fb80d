"""Typed values carried by HSES answers: the project's vocabulary (PROTOCOL.md §4, §5).

Each value knows its wire payload: ``encode()`` gives the bytes a controller sends, and the
``decode(data, encoding)`` classmethod parses them. Wrong-sized data raises ProtocolError.
"""

from __future__ import annotations

import re
import struct
from dataclasses import dataclass, field
from enum import Enum, IntEnum

from ._fast import trusted
from .errors import InvalidRequest, ProtocolError
from .text import DEFAULT_ENCODING, Text

_TWO_WORDS = struct.Struct("<II")
_POSITION = struct.Struct("<13i")
_EIGHT = struct.Struct("<8i")


def _need(data: bytes, size: int, what: str, *, at_least: int | None = None) -> bytes:
    if type(data) is not bytes:
        data = bytes(data)
    low = size if at_least is None else at_least
    if not low <= len(data) <= size:
        want = f"{size}" if at_least is None else f"{at_least}-{size}"
        raise ProtocolError(f"{what}: expected {want} bytes of data, got {len(data)}")
    return data


# --------------------------------------------------------------------------- status (§5.3)

class Cycle(IntEnum):
    """STEP / 1 CYCLE / AUTO (continuous); the values are those of command 0x84."""

    STEP = 1
    ONE_CYCLE = 2
    AUTO = 3

    @property
    def label(self) -> str:
        return {1: "STEP", 2: "1 CYCLE", 3: "AUTO"}[self.value]


class Mode(Enum):
    TEACH = "TEACH"
    PLAY = "PLAY"
    UNKNOWN = "?"


_DATA1 = ("step", "one_cycle", "auto_continuous", "running", "speed_limited", "teach", "play", "command_remote")
_DATA2 = (None, "hold_pendant", "hold_external", "hold_command", "alarm", "error", "servo_on", None)


@dataclass(frozen=True)
class Status:
    """Status information (0x72): two data words of named bits."""

    data1: int
    data2: int

    SIZE = 8

    @classmethod
    def from_flags(cls, **flags: bool) -> "Status":
        d1 = d2 = 0
        for name, on in flags.items():
            if name in _DATA1:
                d1 |= bool(on) << _DATA1.index(name)
            elif name in _DATA2:
                d2 |= bool(on) << _DATA2.index(name)
            else:
                raise TypeError(f"unknown status bit {name!r}")
        return cls(d1, d2)

    @classmethod
    def decode(cls, data: bytes, encoding: str = DEFAULT_ENCODING) -> "Status":
        d1, d2 = _TWO_WORDS.unpack(_need(data, 8, "status"))
        return trusted(cls, {"data1": d1, "data2": d2})

    def encode(self) -> bytes:
        return struct.pack("<II", self.data1, self.data2)

    def _bit(self, word: int, index: int) -> bool:
        return bool(word >> index & 1)

    step = property(lambda s: s._bit(s.data1, 0))
    one_cycle = property(lambda s: s._bit(s.data1, 1))
    auto_continuous = property(lambda s: s._bit(s.data1, 2))
    running = property(lambda s: s._bit(s.data1, 3))
    #: "in-guard safe operation" on DX100/FS100, "speed limited" on YRC1000: the same bit (§0.1)
    speed_limited = property(lambda s: s._bit(s.data1, 4))
    teach = property(lambda s: s._bit(s.data1, 5))
    play = property(lambda s: s._bit(s.data1, 6))
    command_remote = property(lambda s: s._bit(s.data1, 7))
    hold_pendant = property(lambda s: s._bit(s.data2, 1))
    hold_external = property(lambda s: s._bit(s.data2, 2))
    hold_command = property(lambda s: s._bit(s.data2, 3))
    alarm = property(lambda s: s._bit(s.data2, 4))
    error = property(lambda s: s._bit(s.data2, 5))
    servo_on = property(lambda s: s._bit(s.data2, 6))

    @property
    def cycle(self) -> Cycle | None:
        for cycle, on in ((Cycle.STEP, self.step), (Cycle.ONE_CYCLE, self.one_cycle), (Cycle.AUTO, self.auto_continuous)):
            if on:
                return cycle
        return None

    @property
    def mode(self) -> Mode:
        if self.play and not self.teach:
            return Mode.PLAY
        if self.teach and not self.play:
            return Mode.TEACH
        return Mode.UNKNOWN

    @property
    def hold(self) -> bool:
        return self.hold_pendant or self.hold_external or self.hold_command

    @property
    def hold_sources(self) -> tuple[str, ...]:
        """Where the hold comes from, in the pendant's words."""
        names = (("pendant", self.hold_pendant), ("external", self.hold_external), ("command", self.hold_command))
        return tuple(name for name, on in names if on)

    def bits(self) -> dict[str, bool]:
        """Every defined bit by name (for tables and --json)."""
        return {name: getattr(self, name) for name in _DATA1 + tuple(n for n in _DATA2 if n)}


# --------------------------------------------------------------------------- alarms (§4.5, §5.1, §5.2)

class AlarmCategory(IntEnum):
    """Alarm history classes of 0x71; the value is the instance offset of entry 0."""

    MAJOR = 0
    MINOR = 1000
    USER_SYSTEM = 2000
    USER = 3000
    OFFLINE = 4000

    @property
    def label(self) -> str:
        return {0: "major failure", 1000: "monitor (minor)", 2000: "user (system)", 3000: "user (user)",
                4000: "off-line"}[self.value]

    @classmethod
    def of_instance(cls, instance: int) -> tuple["AlarmCategory", int]:
        base, entry = divmod(instance, 1000)
        if not 1 <= entry <= 100 or base > 4:
            raise ValueError(f"{instance} is not an alarm history instance")
        return cls(base * 1000), entry


@dataclass(frozen=True)
class Alarm:
    """One alarm record; the sub-code strings are present only from 0x30A / 0x30B (268 bytes)."""

    code: int
    data: int = 0
    type: int = 0
    time: Text = field(default_factory=lambda: Text(b""))
    name: Text = field(default_factory=lambda: Text(b""))
    sub_code_info: Text | None = None
    sub_code_data: Text | None = None
    sub_code_reverse: Text | None = None

    SIZE = 60
    DETAIL_SIZE = 268

    @property
    def empty(self) -> bool:
        """An empty slot: code 0 (PROTOCOL.md §5.1)."""
        return self.code == 0

    @classmethod
    def decode(cls, data: bytes, encoding: str = DEFAULT_ENCODING) -> "Alarm":
        data = bytes(data)
        if len(data) not in (cls.SIZE, cls.DETAIL_SIZE):
            raise ProtocolError(f"alarm: expected 60 or 268 bytes of data, got {len(data)}")
        code, sub, kind = struct.unpack_from("<III", data)
        time = Text.from_field(data[12:28], encoding)
        name = Text.from_field(data[28:60], encoding)
        if len(data) == cls.SIZE:
            return cls(code, sub, kind, time, name)
        return cls(code, sub, kind, time, name, Text.from_field(data[60:76], encoding),
                   Text.from_field(data[76:172], encoding), Text.from_field(data[172:268], encoding))

    def encode(self) -> bytes:
        out = struct.pack("<III", self.code, self.data, self.type) + self.time.field(16) + self.name.field(32)
        if self.sub_code_info is not None:
            out += (self.sub_code_info.field(16) + (self.sub_code_data or Text(b"")).field(96)
                    + (self.sub_code_reverse or Text(b"")).field(96))
        return out


# --------------------------------------------------------------------------- job (§5.4)

@dataclass(frozen=True)
class JobInfo:
    """Executing job: name, line, step and speed override (0.01 % units)."""

    name: Text
    line: int
    step: int
    speed_override_raw: int

    SIZE = 44

    @property
    def speed_override_percent(self) -> float:
        return self.speed_override_raw / 100

    @classmethod
    def decode(cls, data: bytes, encoding: str = DEFAULT_ENCODING) -> "JobInfo":
        data = _need(data, 44, "job information")
        line, step, speed = struct.unpack_from("<III", data, 32)
        return cls(Text.from_field(data[:32], encoding), line, step, speed)

    def encode(self) -> bytes:
        return self.name.field(32) + struct.pack("<III", self.line, self.step, self.speed_override_raw)


# --------------------------------------------------------------------------- control groups, axes (§5.5)

_GROUP = re.compile(r"^(R|B|S)([0-9]{1,2})$")
_GROUP_MAX = {"R": 8, "B": 8, "S": 24}


@dataclass(frozen=True, order=True)
class ControlGroup:
    """A control group in the pendant's words: R1-R8 (robots), B1-B8 (bases), S1-S24 (stations)."""

    kind: str
    number: int

    def __post_init__(self) -> None:
        if self.kind not in _GROUP_MAX or not 1 <= self.number <= _GROUP_MAX[self.kind]:
            raise InvalidRequest(f"{self.kind}{self.number} is not a control group (R1-R8, B1-B8, S1-S24)")

    @classmethod
    def parse(cls, text: "str | ControlGroup") -> "ControlGroup":
        if isinstance(text, ControlGroup):
            return text
        match = _GROUP.match(text.strip().upper())
        if not match:
            raise InvalidRequest(f"{text!r} is not a control group (R1-R8, B1-B8, S1-S24)")
        return cls(match.group(1), int(match.group(2)))

    @property
    def pulse_instance(self) -> int:
        return {"R": 0, "B": 10, "S": 20}[self.kind] + self.number

    @property
    def cartesian_instance(self) -> int:
        if self.kind == "S":
            raise InvalidRequest("stations have no cartesian position")
        return {"R": 100, "B": 110}[self.kind] + self.number

    @classmethod
    def of_instance(cls, instance: int) -> tuple["ControlGroup", bool]:
        """(group, cartesian) for an instance of 0x74-0x77; ValueError when it is none."""
        for base, kind, cartesian in ((110, "B", True), (100, "R", True), (20, "S", False), (10, "B", False),
                                      (0, "R", False)):
            if instance > base:
                try:
                    return cls(kind, instance - base), cartesian
                except InvalidRequest:
                    break
        raise ValueError(f"instance {instance} is not a control group")

    def __str__(self) -> str:
        return f"{self.kind}{self.number}"


@dataclass(frozen=True)
class AxisConfig:
    """Axis names of a control group (0x74), 8 slots; an empty name means the axis is absent."""

    names: tuple[str, ...]

    SIZE = 32

    @property
    def present(self) -> tuple[str, ...]:
        return tuple(n for n in self.names if n)

    @classmethod
    def decode(cls, data: bytes, encoding: str = DEFAULT_ENCODING) -> "AxisConfig":
        data = _need(data, 32, "axis configuration")
        return cls(tuple(Text.from_field(data[i:i + 4], "ascii").text for i in range(0, 32, 4)))

    def encode(self) -> bytes:
        names = tuple(self.names) + ("",) * (8 - len(self.names))
        return b"".join(Text.of(n, "ascii").field(4) for n in names[:8])


@dataclass(frozen=True)
class AxisValues:
    """Eight signed per-axis values in axis order: torque (%), position error (pulse), temperatures (°C).

    ``received``: how many axes the answer carried (24/28-byte answers, §5.8; one element for a
    0x0411 single read); the others read 0 in ``values`` but are not known: ``axis(i)`` is None.
    """

    values: tuple[int, ...]
    received: int = field(default=8, compare=False)

    SIZE = 32

    @classmethod
    def decode(cls, data: bytes, encoding: str = DEFAULT_ENCODING) -> "AxisValues":
        # The dissector and fs100 tolerate 24/28-byte answers (§5.8).
        data = _need(data, 32, "axis values", at_least=24)
        if len(data) == 32:  # the usual answer, on the path of every dashboard poll
            return trusted(cls, {"values": _EIGHT.unpack(data)})
        return cls._words(data)

    @classmethod
    def decode_single(cls, data: bytes, encoding: str = DEFAULT_ENCODING) -> "AxisValues":
        """A 0x0E read of 0x0411: one element (4 bytes), or the whole record some controllers send."""
        data = _need(data, 32, "axis values (single)", at_least=4)
        if 4 < len(data) < 24:
            raise ProtocolError(f"axis values (single): expected 4 or 24-32 bytes of data, got {len(data)}")
        return cls._words(data)

    @classmethod
    def _words(cls, data: bytes) -> "AxisValues":
        if len(data) % 4:
            raise ProtocolError(f"axis values: {len(data)} bytes is not a whole number of int32")
        if len(data) == 32:
            return trusted(cls, {"values": _EIGHT.unpack(data)})
        values = struct.unpack(f"<{len(data) // 4}i", data)
        return trusted(cls, {"values": values + (0,) * (8 - len(values)), "received": len(values)})

    def axis(self, index: int) -> int | None:
        """Axis ``index`` (0-based), or None when the answer did not carry it."""
        return self.values[index] if index < self.received else None

    def encode(self) -> bytes:
        values = tuple(self.values) + (0,) * (8 - len(self.values))
        return struct.pack("<8i", *values[:8])


# --------------------------------------------------------------------------- positions (§4.2-§4.4)

class Frame(IntEnum):
    """Data type of a position record. Beware: move commands number USER/TOOL the other way round (§4.2)."""

    PULSE = 0
    BASE = 16
    ROBOT = 17
    TOOL = 18
    USER = 19

    @property
    def cartesian(self) -> bool:
        return self is not Frame.PULSE


_FRAMES = {frame.value: frame for frame in Frame}

_FIGURE_BITS = ("back", "lower_arm", "no_flip", "r_ge_180", "t_ge_180", "s_ge_180", "redundant_back",
                "use_stored_figure")
_FIGURE_WORDS = (("front", "back"), ("upper arm", "lower arm"), ("flip", "no flip"), ("R<180", "R>=180"),
                 ("T<180", "T>=180"), ("S<180", "S>=180"))


class Figure(int):
    """Figure (posture, "type") bits of a cartesian position (§4.3)."""

    def bits(self) -> dict[str, bool]:
        return {name: bool(self >> i & 1) for i, name in enumerate(_FIGURE_BITS)}

    def describe(self) -> str:
        """The posture in the pendant's words, e.g. "front, upper arm, no flip"."""
        words = [pair[self >> i & 1] for i, pair in enumerate(_FIGURE_WORDS)]
        return ", ".join(words[:3]) + ("; " + " ".join(words[3:]) if self & 0x38 else "")


def _scale(frame: Frame, axis: int) -> tuple[float, str]:
    if not frame.cartesian:
        return 1.0, "pulse"
    return (0.001, "mm") if axis < 3 else (0.0001, "deg")


@dataclass(frozen=True)
class Position:
    """A robot position record: current position (0x75) or a P variable (0x7F). Raw counts kept."""

    frame: Frame
    axes: tuple[int, ...]
    figure: Figure = Figure(0)
    tool: int = 0
    user_frame: int = 0
    extended_figure: int = 0
    #: Axes the answer carried (44-52-byte answers, §4.2); ``axis(i)`` is None beyond them.
    received: int = field(default=8, compare=False)

    SIZE = 52

    def __post_init__(self) -> None:
        object.__setattr__(self, "frame", Frame(self.frame))
        object.__setattr__(self, "figure", Figure(self.figure))
        axes = tuple(int(a) for a in self.axes)
        if len(axes) > 8:
            raise InvalidRequest("a position has at most 8 axes")
        object.__setattr__(self, "axes", axes + (0,) * (8 - len(axes)))

    @classmethod
    def decode(cls, data: bytes, encoding: str = DEFAULT_ENCODING) -> "Position":
        # Accept 44-52 bytes: some controllers omit axes 7/8 (§4.2).
        data = _need(data, 52, "position", at_least=44)
        if len(data) % 4:
            raise ProtocolError(f"position: {len(data)} bytes is not a whole number of int32")
        words = _POSITION.unpack(data) if len(data) == 52 else struct.unpack(f"<{len(data) // 4}i", data)
        frame = _FRAMES.get(words[0])
        if frame is None:
            raise ProtocolError(f"position: unknown data type {words[0]}")
        axes = words[5:]
        if len(axes) < 8:
            axes += (0,) * (8 - len(axes))
        # What __post_init__ would normalise is already normal: Frame, Figure, 8 ints.
        fields_ = {"frame": frame, "axes": axes, "figure": Figure(words[1] & 0xFFFFFFFF),
                   "tool": words[2], "user_frame": words[3], "extended_figure": words[4]}
        if len(words) < 13:
            fields_["received"] = len(words) - 5
        return trusted(cls, fields_)

    def axis(self, index: int) -> int | None:
        """Raw axis ``index`` (0-based), or None when the answer did not carry it."""
        return self.axes[index] if index < self.received else None

    @property
    def frame_label(self) -> str:
        """The frame with its raw data-type number: "TOOL (type 18)". Sources disagree on 18/19
        (§4.2: Yaskawa's dissector has 18 = user, 19 = tool), so the number is always shown."""
        return f"{self.frame.name} (type {int(self.frame)})"

    def encode(self) -> bytes:
        return struct.pack("<13i", int(self.frame), int(self.figure), self.tool, self.user_frame,
                           self.extended_figure, *self.axes)

    def values(self) -> tuple[float, ...]:
        """Axis values in display units: mm and degrees for cartesian data, pulses otherwise."""
        return tuple(raw * _scale(self.frame, i)[0] for i, raw in enumerate(self.axes))

    def unit(self, axis: int) -> str:
        return _scale(self.frame, axis)[1]

    def with_values(self, values: "tuple[float, ...] | list[float]") -> "Position":
        """A copy with axes given in display units (mm / deg / pulse), rounded to raw counts."""
        raw = tuple(round(v / _scale(self.frame, i)[0]) for i, v in enumerate(values))
        return Position(self.frame, raw, self.figure, self.tool, self.user_frame, self.extended_figure)


@dataclass(frozen=True)
class BasePosition:
    """A base-axis (BP) or station (EX) position variable: data type + 8 axes (§4.4)."""

    frame: Frame
    axes: tuple[int, ...]

    SIZE = 36

    def __post_init__(self) -> None:
        object.__setattr__(self, "frame", Frame(self.frame))
        axes = tuple(int(a) for a in self.axes)
        if len(axes) > 8:
            raise InvalidRequest("a base/station position has at most 8 axes")
        object.__setattr__(self, "axes", axes + (0,) * (8 - len(axes)))

    @classmethod
    def decode(cls, data: bytes, encoding: str = DEFAULT_ENCODING) -> "BasePosition":
        words = struct.unpack("<9i", _need(data, 36, "base/station position"))
        try:
            frame = Frame(words[0])
        except ValueError:
            raise ProtocolError(f"base/station position: unknown data type {words[0]}") from None
        return cls(frame, words[1:])

    def encode(self) -> bytes:
        return struct.pack("<9i", int(self.frame), *self.axes)

    def values(self) -> tuple[float, ...]:
        # BP in base coordinates is in µm like X/Y/Z (§4.4).
        scale = 0.001 if self.frame.cartesian else 1.0
        return tuple(a * scale for a in self.axes)


# --------------------------------------------------------------------------- system data (§5.20, §5.21, §5.25-§5.27)

_ELAPSED = re.compile(r"^\s*(\d+):(\d{2})'(\d{2})\s*$")


@dataclass(frozen=True)
class ManagementTime:
    """An hour meter (0x88): when it started and how long it has run (``hhhhhh:mm'ss``)."""

    start: Text
    elapsed: Text

    SIZE = 28

    @classmethod
    def decode(cls, data: bytes, encoding: str = DEFAULT_ENCODING) -> "ManagementTime":
        # 28 bytes or more (§5.20: moto-hses' mock sends 32; every open client reads the first 28).
        data = _need(data, 479, "management time", at_least=28)
        return cls(Text.from_field(data[:16], encoding), Text.from_field(data[16:28], encoding))

    def encode(self) -> bytes:
        return self.start.field(16) + self.elapsed.field(12)

    @property
    def elapsed_seconds(self) -> int | None:
        match = _ELAPSED.match(self.elapsed.text)
        if not match:
            return None
        hours, minutes, seconds = map(int, match.groups())
        return hours * 3600 + minutes * 60 + seconds

    @property
    def elapsed_hours(self) -> float | None:
        total = self.elapsed_seconds
        return None if total is None else total / 3600


@dataclass(frozen=True)
class SystemInfo:
    """System information (0x89): software version, model or application, parameter version."""

    software_version: Text
    model: Text
    parameter_version: Text

    SIZE = 48

    @classmethod
    def decode(cls, data: bytes, encoding: str = DEFAULT_ENCODING) -> "SystemInfo":
        data = _need(data, 48, "system information")
        return cls(Text.from_field(data[:24], encoding), Text.from_field(data[24:40], encoding),
                   Text.from_field(data[40:48], encoding))

    def encode(self) -> bytes:
        return self.software_version.field(24) + self.model.field(16) + self.parameter_version.field(8)


@dataclass(frozen=True)
class RegenPower:
    """Regenerative power (0x0412, YRC1000 YAS4.90+): per servo board today / yesterday / cumulative."""

    valid_boards: int
    state: int  # 0 servo off, 1 consuming, 2 regenerating
    unit: int  # 0 kWh, 1 0.01 kWh
    boards: tuple[tuple[int, int, int], ...]

    SIZE = 104

    @classmethod
    def decode(cls, data: bytes, encoding: str = DEFAULT_ENCODING) -> "RegenPower":
        data = _need(data, 104, "regenerative power")
        mask, state, unit = struct.unpack_from("<IBB", data)
        words = struct.unpack_from("<24i", data, 8)
        return cls(mask, state, unit, tuple(tuple(words[i:i + 3]) for i in range(0, 24, 3)))  # type: ignore[misc]

    def encode(self) -> bytes:
        boards = list(self.boards) + [(0, 0, 0)] * (8 - len(self.boards))
        return struct.pack("<IBBxx", self.valid_boards, self.state, self.unit) + struct.pack(
            "<24i", *(w for board in boards[:8] for w in board))


@dataclass(frozen=True)
class ConverterTemperature:
    """Converter temperature of one servo board (0x0413), °C; five reserved words follow on the wire."""

    celsius: int
    reserved: tuple[int, ...] = (0, 0, 0, 0, 0)

    SIZE = 24

    @classmethod
    def decode(cls, data: bytes, encoding: str = DEFAULT_ENCODING) -> "ConverterTemperature":
        words = struct.unpack("<6i", _need(data, 24, "converter temperature"))
        return cls(words[0], words[1:])

    @classmethod
    def decode_single(cls, data: bytes, encoding: str = DEFAULT_ENCODING) -> "ConverterTemperature":
        """A 0x0E read of 0x0413: one element (the temperature, 4 bytes) or the whole 24-byte record."""
        data = bytes(data)
        if len(data) == 4:
            return cls(struct.unpack("<i", data)[0])
        if len(data) != 24:
            raise ProtocolError(f"converter temperature (single): expected 4 or 24 bytes of data, got {len(data)}")
        return cls.decode(data)

    def encode(self) -> bytes:
        reserved = tuple(self.reserved) + (0,) * (5 - len(self.reserved))
        return struct.pack("<6i", self.celsius, *reserved[:5])
