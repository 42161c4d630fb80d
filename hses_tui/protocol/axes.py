"""Control groups and per-axis values (0x74, 0x76, 0x77, 0x0411; PROTOCOL.md §5.5-§5.8, §5.25)."""

from __future__ import annotations

import re
import struct
from dataclasses import dataclass, field

from ._fast import remember, trusted
from .errors import InvalidRequest, ProtocolError
from .text import DEFAULT_ENCODING, Text
from .values import _need

_EIGHT = struct.Struct("<8i")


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
        if type(data) is bytes and cls is AxisValues:
            seen = _SEEN.get(data)  # the same answer as before (a still robot): its value
            if seen is not None:
                return seen
        # The dissector and fs100 tolerate 24/28-byte answers (§5.8).
        data = _need(data, 32, "axis values", at_least=24)
        if len(data) == 32:  # the usual answer, on the path of every dashboard poll
            values = trusted(cls, {"values": _EIGHT.unpack(data)})
            return remember(_SEEN, data, values) if cls is AxisValues else values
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


_SEEN: dict[bytes, AxisValues] = {}  # AxisValues.decode's values by their data bytes (_fast.remember)
