"""The status words (0x72, PROTOCOL.md §5.3): mode, cycle, running, holds, alarm, servo."""

from __future__ import annotations

import struct
from enum import Enum, IntEnum

from ._fast import remember
from ._plain import Frozen, _set
from .encoding import DEFAULT_ENCODING
from .values import _need

_TWO_WORDS = struct.Struct("<II")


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


class Status(Frozen):
    """Status information (0x72): two data words of named bits. Frozen, hashable (_plain.py)."""

    _FIELDS = __match_args__ = ("data1", "data2")
    __slots__ = _FIELDS
    SIZE = 8

    def __init__(self, data1: int, data2: int) -> None:
        _set(self, "data1", data1)
        _set(self, "data2", data2)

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
        # The status is read ten times a second and seldom changes: equal answers share one
        # frozen value (_SEEN, by the 8 bytes), made once. Making it (unpack, the object, two
        # frozen fields) was most of a status read's decoding (bench 1).
        if type(data) is bytes and cls is Status:
            status = _SEEN.get(data)
            if status is not None:
                return status
        try:
            d1, d2 = _TWO_WORDS.unpack(data)
        except (struct.error, TypeError):  # not 8 bytes: _need says why
            d1, d2 = _TWO_WORDS.unpack(_need(data, 8, "status"))
        status = _new(cls)
        _set_data1(status, d1)  # through the slots: the class refuses attribute assignment
        _set_data2(status, d2)
        if cls is Status and type(data) is bytes:
            return remember(_SEEN, data, status)
        return status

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


_new = object.__new__
_SEEN: dict[bytes, Status] = {}  # Status.decode's values by their 8 data bytes
_set_data1 = Status.data1.__set__  # type: ignore[attr-defined]
_set_data2 = Status.data2.__set__  # type: ignore[attr-defined]
