"""The simulated controller's state (PROTOCOL.md §11.2) and the helpers tests use to set it."""

from __future__ import annotations

import datetime as _dt
import struct
from dataclasses import dataclass, field
from typing import Any

from .config import SimConfig
from .models import MODELS, ModelProfile
from .store import FileStore

TEACH, PLAY = "TEACH", "PLAY"
STEP, ONE_CYCLE, AUTO = "STEP", "ONE_CYCLE", "AUTO"
CYCLES = (STEP, ONE_CYCLE, AUTO)  # 0x84 values 1, 2, 3

# Alarm history categories (§5.2): first instance of each 100-entry class.
MAJOR, MINOR, USER_SYSTEM, USER, OFFLINE = 0, 1000, 2000, 3000, 4000
CATEGORIES = (MAJOR, MINOR, USER_SYSTEM, USER, OFFLINE)
HISTORY_SIZE = 100
ACTIVE_SLOTS = 4

EPOCH = _dt.datetime(2024, 5, 14, 9, 0, 0)  # the controller clock at t = 0 (deterministic)


def fit(raw: bytes, width: int) -> bytes:
    """A NUL-padded fixed-width field (§4.1); longer text is cut (the pendant cannot hold more)."""
    return raw[:width].ljust(width, b"\x00")


def cut(raw: bytes) -> bytes:
    """Bytes up to the first NUL."""
    end = raw.find(b"\x00")
    return raw if end < 0 else raw[:end]


@dataclass
class AlarmRecord:
    """One alarm (§4.5): raw text bytes kept as given, never re-encoded."""

    code: int
    data: int = 0
    type: int = 1
    time: bytes = b""
    name: bytes = b""
    sub_info: bytes = b""
    sub_data: bytes = b""
    sub_reverse: bytes = b""
    resettable: bool = True

    def record(self, extended: bool = False) -> bytes:
        """60-byte record, or the 268-byte one of 0x30A/0x30B."""
        out = struct.pack("<III", self.code, self.data, self.type) + fit(self.time, 16) + fit(self.name, 32)
        if extended:
            out += fit(self.sub_info, 16) + fit(self.sub_data, 96) + fit(self.sub_reverse, 96)
        return out

    def element(self, attribute: int) -> bytes:
        """One element for Get_Attribute_Single (0x70 attributes 1-5, 0x30A 1-8)."""
        parts = [struct.pack("<I", self.code), struct.pack("<I", self.data), struct.pack("<I", self.type),
                 fit(self.time, 16), fit(self.name, 32), fit(self.sub_info, 16), fit(self.sub_data, 96),
                 fit(self.sub_reverse, 96)]
        return parts[attribute - 1]


EMPTY_ALARM = AlarmRecord(code=0, type=0)

ROBOT_AXES = (b"S", b"L", b"U", b"R", b"B", b"T", b"E")
CARTESIAN_AXES = (b"X", b"Y", b"Z", b"Rx", b"Ry", b"Rz")
# cartesian = BASE + K * pulse (a simple invertible stand-in for kinematics; §4.2 units µm / 0.0001°).
# Jobs stay within about ±40000 pulses, so the angles stay inside ±180° without wrapping.
_CART_BASE = (800_000, 0, 600_000, 1_650_000, 0, 0)
_CART_K = (2, 3, -2, 3, 3, 3)


@dataclass
class Group:
    """One control group: R1..R8 (robot), B1..B8 (base), S1..S24 (station)."""

    kind: str
    number: int
    axis_count: int
    pulse: list[int] = field(default_factory=lambda: [0] * 8)
    cartesian: list[int] = field(default_factory=lambda: [0] * 8)
    figure: int = 0
    tool: int = 0
    user_frame: int = 0
    extended_figure: int = 0
    position_error: list[int] = field(default_factory=lambda: [0] * 8)
    torque: list[int] = field(default_factory=lambda: [0] * 8)
    encoder_temperature: list[int] = field(default_factory=lambda: [0] * 8)
    home: list[int] = field(default_factory=lambda: [0] * 8)
    #: Names served by 0x74 instead of the standard ones (the hostile-text mode, sim/hostile.py).
    names_served: tuple[list[bytes], list[bytes]] | None = None

    @property
    def name(self) -> str:
        return f"{self.kind}{self.number}"

    @property
    def pulse_instance(self) -> int:
        return {"R": 0, "B": 10, "S": 20}[self.kind] + self.number

    @property
    def axis_names(self) -> list[bytes]:
        if self.names_served is not None:
            return self.names_served[0]
        if self.kind == "R":
            names = list(ROBOT_AXES[: self.axis_count])
        else:
            names = [str(i + 1).encode() for i in range(self.axis_count)]
        return names + [b""] * (8 - len(names))

    @property
    def cartesian_names(self) -> list[bytes]:
        if self.names_served is not None:
            return self.names_served[1]
        names = list(CARTESIAN_AXES) if self.kind == "R" else [b"X", b"Y", b"Z"][: self.axis_count]
        return names + [b""] * (8 - len(names))

    def set_pulse(self, values: list[int] | tuple[int, ...]) -> None:
        """Set pulses (absent axes stay 0) and recompute the cartesian position."""
        self.pulse = [int(v) if i < self.axis_count else 0 for i, v in enumerate(list(values)[:8])]
        self.pulse += [0] * (8 - len(self.pulse))
        if self.kind == "R":
            self.cartesian = [_CART_BASE[i] + _CART_K[i] * self.pulse[i] for i in range(6)] + [0, 0]

    def set_cartesian(self, values: list[int] | tuple[int, ...]) -> None:
        """Set the cartesian position exactly; pulses follow by the inverse map."""
        vals = [int(v) for v in list(values)[:6]] + [0] * (6 - len(values))
        self.cartesian = vals + [0, 0]
        self.pulse[:6] = [round((vals[i] - _CART_BASE[i]) / _CART_K[i]) for i in range(6)]

    @staticmethod
    def pulse_for(cartesian: list[int] | tuple[int, ...]) -> list[int]:
        return [round((cartesian[i] - _CART_BASE[i]) / _CART_K[i]) for i in range(6)]


@dataclass
class Task:
    """One job task (0 = master): 0x73 job name / line / step / speed override (0.01 %)."""

    job: bytes = b""
    line: int = 0
    step: int = 0
    speed_override: int = 10000


@dataclass
class ManagementTime:
    """One hour meter of 0x88 (§5.20): start time text and elapsed seconds (shown hhhhhh:mm'ss)."""

    start: bytes
    seconds: float = 0.0

    def elapsed(self) -> bytes:
        s = int(self.seconds)
        return f"{s // 3600:06d}:{s // 60 % 60:02d}'{s % 60:02d}".encode()


VAR_NAMES = ("B", "I", "D", "R", "S", "P", "BP", "EX", "M", "IO")


def var_name(var: Any) -> str:
    """Accept "B", VarType.B or anything with a ``name``."""
    name = var if isinstance(var, str) else getattr(var, "name", str(var))
    name = name.upper()
    if name not in VAR_NAMES:
        raise ValueError(f"unknown variable type {var!r}")
    return name


def address(var: str, index: int) -> str:
    """Operator spelling of an address, as protocol.Address prints it: B005, M010, IO1001, IO0001."""
    return f"{var}{index:04d}" if var == "IO" else f"{var}{index:03d}"


class ControllerState:
    """Everything a controller would report; tests read and change it directly."""

    def __init__(self, config: SimConfig) -> None:
        self.config = config
        self.profile: ModelProfile = MODELS[config.model]
        enc = config.encoding
        self.encoding = enc
        self.mode = TEACH
        self.remote = False
        self.cycle = AUTO
        self.running = False
        self.speed_limited = False
        self.hold_pendant = False
        self.hold_external = False
        self.hold_command = False
        self.servo = False
        self.error = False
        self.hlock = False
        self.alarms: list[AlarmRecord] = []
        self.history: dict[int, list[AlarmRecord]] = {c: [] for c in CATEGORIES}
        self.tasks = [Task() for _ in range(self.profile.tasks)]
        self.groups: list[Group] = [Group("R", n + 1, 6) for n in range(config.robots)]
        if config.base_axes:
            self.groups.append(Group("B", 1, config.base_axes))
        if config.station_axes:
            self.groups.append(Group("S", 1, config.station_axes))
        for g in self.groups:
            g.set_pulse([0] * 8)
        self.io: dict[int, int] = {}
        self.registers = [0] * 1000
        self.b = [0] * config.b_count
        self.i = [0] * config.i_count
        self.d = [0] * config.d_count
        self.r = [0.0] * config.r_count
        self.s = [b""] * config.s_count  # raw bytes, up to 32 (the 16-byte view shows the first 16)
        self.p: list[tuple[int, ...] | None] = [None] * config.p_count  # 13 ints (§4.2)
        self.bp: list[tuple[int, ...] | None] = [None] * config.bp_count  # 9 ints (§4.4)
        self.ex: list[tuple[int, ...] | None] = [None] * config.ex_count
        self.system_info: dict[int, tuple[bytes, bytes, bytes]] = {}
        self.management: dict[int, ManagementTime] = {}
        self.converter_temperature = [0] * self.profile.servo_boards
        self.regen_mask = 0
        self.regen_status = 0
        self.regen_unit = 1
        self.regen_values = [(0, 0, 0)] * 8
        self.pendant_message = b""
        self.files = FileStore(enc)
        self.clock = 0.0  # seconds since power-on

    # -- status (§5.3) ---------------------------------------------------------------------------
    @property
    def alarm(self) -> bool:
        return bool(self.alarms)

    def status_words(self) -> tuple[int, int]:
        d1 = {STEP: 0x01, ONE_CYCLE: 0x02, AUTO: 0x04}[self.cycle]
        d1 |= 0x08 * self.running | 0x10 * self.speed_limited
        d1 |= 0x20 if self.mode == TEACH else 0x40
        d1 |= 0x80 * self.remote
        d2 = 0x02 * self.hold_pendant | 0x04 * self.hold_external | 0x08 * self.hold_command
        d2 |= 0x10 * self.alarm | 0x20 * self.error | 0x40 * self.servo
        return d1, d2

    def set_mode(self, mode: Any, remote: bool | None = None) -> None:
        """Pendant key: TEACH or PLAY (str or an enum with that name); optionally command remote."""
        name = (mode if isinstance(mode, str) else mode.name).upper()
        if name not in (TEACH, PLAY):
            raise ValueError(f"mode must be TEACH or PLAY, not {mode!r}")
        if name == TEACH and self.running:
            self.running = False  # switching the key stops playback
        self.mode = name
        if remote is not None:
            self.remote = remote

    def set_remote(self, on: bool) -> None:
        self.remote = on

    def set_servo(self, on: bool) -> None:
        self.servo = on
        if not on:
            self.running = False

    def set_cycle(self, cycle: Any) -> None:
        name = (cycle if isinstance(cycle, str) else cycle.name).upper()
        if name not in CYCLES:
            raise ValueError(f"cycle must be one of {CYCLES}")
        self.cycle = name

    # -- alarms (§5.1, §5.2) ---------------------------------------------------------------------
    def now_text(self) -> bytes:
        return (EPOCH + _dt.timedelta(seconds=int(self.clock))).strftime("%Y/%m/%d %H:%M").encode()

    def _text(self, value: str | bytes) -> bytes:
        return value if isinstance(value, bytes) else value.encode(self.encoding, errors="replace")

    def raise_alarm(self, code: int, name: str | bytes, data: int = 0, type: int = 1,
                    time: str | bytes | None = None, category: int | None = None,
                    sub_info: str | bytes = b"", sub_data: str | bytes = b"", sub_reverse: str | bytes = b"",
                    resettable: bool = True, history: bool = True) -> AlarmRecord:
        """Raise an alarm: newest first in the four active slots, recorded in its history class,
        playback stops (an alarm halts the job)."""
        rec = AlarmRecord(code, data, type, self._text(time) if time is not None else self.now_text(),
                          self._text(name), self._text(sub_info), self._text(sub_data),
                          self._text(sub_reverse), resettable)
        self.alarms.insert(0, rec)
        del self.alarms[ACTIVE_SLOTS:]
        if history:
            self.add_history(rec, category if category is not None else (MAJOR if code < 1000 else MINOR))
        self.running = False
        return rec

    def add_history(self, rec: AlarmRecord, category: int = MAJOR) -> None:
        entries = self.history[category]
        entries.insert(0, rec)
        del entries[HISTORY_SIZE:]

    def clear_alarms(self) -> None:
        self.alarms.clear()

    def reset_alarms(self) -> None:
        """RESET (0x82 instance 1): clears the alarms that can be reset."""
        self.alarms = [a for a in self.alarms if not a.resettable]

    # -- groups and tasks ------------------------------------------------------------------------
    def group(self, name: str) -> Group:
        for g in self.groups:
            if g.name == name.upper():
                return g
        raise KeyError(f"no control group {name}")

    def group_by_instance(self, instance: int) -> Group | None:
        """Pulse instances: 1-8 R, 11-18 B, 21-44 S (§5.5)."""
        for g in self.groups:
            if g.pulse_instance == instance:
                return g
        return None

    @property
    def job(self) -> Task:
        return self.tasks[0]

    # -- variables -------------------------------------------------------------------------------
    def _table(self, var: str) -> list[Any]:
        return {"B": self.b, "I": self.i, "D": self.d, "R": self.r, "S": self.s, "P": self.p,
                "BP": self.bp, "EX": self.ex, "M": self.registers}[var]

    def count(self, var: str) -> int:
        return 10000 if var == "IO" else len(self._table(var))

    def set_variable(self, var: Any, index: int, value: Any) -> None:
        """Set a variable as a test would: ints, floats, str/bytes for S, 13-int (P) or 9-int
        (BP/EX) tuples, or None to make a P/BP/EX variable undefined. ``var`` may be "IO"."""
        name = var_name(var)
        if name == "IO":
            self.io[index] = int(value) & 0xFF
            return
        table = self._table(name)
        if name == "S":
            value = self._text(value)[:32]
        elif name in ("P", "BP", "EX"):
            value = None if value is None else _position_tuple(value, 13 if name == "P" else 9)
        elif name == "R":
            value = struct.unpack("<f", struct.pack("<f", float(value)))[0]
        else:
            value = int(value)
        table[index] = value

    def get_variable(self, var: Any, index: int) -> Any:
        name = var_name(var)
        if name == "IO":
            return self.io.get(index, 0)
        return self._table(name)[index]


def _position_tuple(value: Any, size: int) -> tuple[int, ...]:
    """Accept a tuple of ints, or a protocol Position/BasePosition value (frame + axes)."""
    if isinstance(value, (tuple, list)):
        vals = [int(v) for v in value]
    elif size == 13:
        vals = [int(value.frame), int(value.figure), value.tool, value.user_frame, int(value.extended_figure),
                *value.axes]
    else:
        vals = [int(value.frame), *value.axes]
    if len(vals) != size:
        raise ValueError(f"a position needs {size} values, got {len(vals)}")
    return tuple(vals)
