"""System data: hour meters, system information, regenerative power, converter temperature
(0x88, 0x89, 0x0412, 0x0413; PROTOCOL.md §5.20, §5.21, §5.25-§5.27)."""

from __future__ import annotations

import re
import struct
from dataclasses import dataclass

from .errors import ProtocolError
from .text import DEFAULT_ENCODING, Text
from .values import _need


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
