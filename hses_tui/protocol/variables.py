"""Variables, registers and I/O bytes: their address spaces, widths and value codecs (PROTOCOL.md §4.6, §6-§8)."""

from __future__ import annotations

import math
import re
import struct
from dataclasses import dataclass
from enum import Enum
from typing import Any

from .errors import InvalidRequest, ProtocolError
from .positions import BasePosition, Position
from .text import DEFAULT_ENCODING, Text, as_text


@dataclass(frozen=True)
class _Spec:
    prefix: str
    single: int
    plural: int
    width: int
    max_plural: int
    default_count: int
    digits: int
    description: str


class VarType(Enum):
    """Each variable type is an independent address space (§7): B005 and I005 are different objects."""

    B = _Spec("B", 0x7A, 0x302, 1, 474, 100, 3, "byte 0-255")
    I = _Spec("I", 0x7B, 0x303, 2, 237, 100, 3, "integer -32768..32767")  # noqa: E741 (the operator's name)
    D = _Spec("D", 0x7C, 0x304, 4, 118, 100, 3, "double integer -2147483648..2147483647")
    R = _Spec("R", 0x7D, 0x305, 4, 118, 100, 3, "real (32-bit float)")
    S = _Spec("S", 0x7E, 0x306, 16, 29, 100, 3, "string")
    P = _Spec("P", 0x7F, 0x307, 52, 9, 128, 3, "robot position")
    BP = _Spec("BP", 0x80, 0x308, 36, 13, 128, 3, "base position")
    EX = _Spec("EX", 0x81, 0x309, 36, 13, 128, 3, "station (external axis) position")
    M = _Spec("M", 0x79, 0x301, 2, 237, 1000, 3, "register 0-65535")
    IO = _Spec("IO", 0x78, 0x300, 1, 474, 9999, 4, "I/O byte (8 signals)")

    @property
    def prefix(self) -> str:
        return self.value.prefix

    @property
    def description(self) -> str:
        return self.value.description

    @property
    def default_count(self) -> int:
        """Standard number of variables (000-099; 0-127 for positions; M000-M999)."""
        return self.value.default_count

    @property
    def positional(self) -> bool:
        return self in (VarType.P, VarType.BP, VarType.EX)

    def single_command(self, s_width: int = 16) -> int:
        if self is VarType.S and s_width == 32:
            return 0x8C
        return self.value.single

    def plural_command(self, s_width: int = 16) -> int:
        if self is VarType.S and s_width == 32:
            return 0x30C
        return self.value.plural

    def width(self, s_width: int = 16) -> int:
        return _s_width(s_width) if self is VarType.S else self.value.width

    def max_plural(self, s_width: int = 16) -> int:
        """Largest count one plural datagram can carry (§6)."""
        if self is VarType.S and _s_width(s_width) == 32:
            return 14
        return self.value.max_plural

    @property
    def even_counts(self) -> bool:
        """Plural B and I/O transfers need an even count (§6)."""
        return self in (VarType.B, VarType.IO)

    # -------------------------------------------------------------- values

    def pack(self, value: Any, s_width: int = 16, encoding: str = DEFAULT_ENCODING) -> bytes:
        """Encode one value in native width; InvalidRequest if it is not a valid value of this type."""
        if self in (VarType.B, VarType.IO):
            return struct.pack("<B", _int_in(self, value, 0, 255))
        if self is VarType.I:
            return struct.pack("<h", _int_in(self, value, -32768, 32767))
        if self is VarType.M:
            return struct.pack("<H", _int_in(self, value, 0, 65535))
        if self is VarType.D:
            return struct.pack("<i", _int_in(self, value, -2**31, 2**31 - 1))
        if self is VarType.R:
            return struct.pack("<f", _real(value))
        if self is VarType.S:
            return as_text(value, encoding).field(_s_width(s_width))
        if self is VarType.P:
            if not isinstance(value, Position):
                raise InvalidRequest("a P variable takes a Position")
            return value.encode()
        if not isinstance(value, BasePosition):
            raise InvalidRequest(f"a {self.prefix} variable takes a BasePosition")
        return value.encode()

    def unpack(self, data: bytes, s_width: int = 16, encoding: str = DEFAULT_ENCODING) -> Any:
        """Decode one value of native width; ProtocolError if the size is wrong."""
        data = bytes(data)
        width = self.width(s_width)
        if len(data) != width:
            raise ProtocolError(f"{self.prefix} value: expected {width} bytes, got {len(data)}")
        if self in (VarType.B, VarType.IO):
            return data[0]
        if self is VarType.I:
            return struct.unpack("<h", data)[0]
        if self is VarType.M:
            return struct.unpack("<H", data)[0]
        if self is VarType.D:
            return struct.unpack("<i", data)[0]
        if self is VarType.R:
            return struct.unpack("<f", data)[0]
        if self is VarType.S:
            return Text.from_field(data, encoding)
        if self is VarType.P:
            return Position.decode(data)
        return BasePosition.decode(data)

    def normalize(self, value: Any, s_width: int = 16, encoding: str = DEFAULT_ENCODING) -> Any:
        """The value as the controller will store it (float32 rounding, encoded text): for read-back checks."""
        return self.unpack(self.pack(value, s_width, encoding), s_width, encoding)

    def parse_value(self, text: str, encoding: str = DEFAULT_ENCODING, s_width: int = 16) -> Any:
        """Parse what an operator typed (``3``, ``0x1F``, ``1.5``, ``TEXT``); InvalidRequest if it is not valid."""
        if self in (VarType.P, VarType.BP, VarType.EX):
            raise InvalidRequest(f"{self.prefix} variables are edited axis by axis, not from one value")
        if self is VarType.S:
            value: Any = Text.of(text, encoding)
        elif self is VarType.R:
            try:
                value = float(text)
            except ValueError:
                raise InvalidRequest(f"{text!r} is not a number") from None
        else:
            try:
                value = int(text.strip(), 0)
            except ValueError:
                raise InvalidRequest(f"{text!r} is not a whole number") from None
        self.pack(value, s_width, encoding)  # range check
        return value


def _s_width(s_width: int) -> int:
    if s_width not in (16, 32):
        raise InvalidRequest("S variables are 16 or 32 bytes wide")
    return s_width


def _int_in(var: VarType, value: Any, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise InvalidRequest(f"{var.prefix} takes a whole number, got {value!r}")
    if not low <= value <= high:
        raise InvalidRequest(f"{var.prefix} values are {low}..{high}, got {value}")
    return value


_FLOAT32_MAX = 3.4028234663852886e38


def _real(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InvalidRequest(f"R takes a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value) or abs(value) > _FLOAT32_MAX:
        raise InvalidRequest(f"R values must be finite 32-bit floats, got {value}")
    return value


# --------------------------------------------------------------------------- addresses

_ADDRESS = re.compile(r"^(BP|EX|IO|B|I|D|R|S|P|M)#?(\d{1,5})$")


@dataclass(frozen=True)
class Address:
    """One variable, register or I/O byte, written the operator's way: ``B005``, ``P001``, ``M010``, ``IO1001``."""

    var: VarType
    index: int

    def __post_init__(self) -> None:
        if self.index < 0:
            raise InvalidRequest("variable numbers start at 0")

    def __str__(self) -> str:
        return f"{self.var.prefix}{self.index:0{self.var.value.digits}d}"

    def __lt__(self, other: "Address") -> bool:  # Enum members do not order; compare by prefix
        return (self.var.prefix, self.index) < (other.var.prefix, other.index)


def parse_address(text: str) -> Address:
    """``"B005"`` -> Address(B, 5). InvalidRequest with the accepted forms otherwise."""
    match = _ADDRESS.match(text.strip().upper())
    if not match:
        raise InvalidRequest(
            f"{text!r} is not a variable address (B000, I000, D000, R000, S000, P000, BP000, EX000, M000, IO1001)"
        )
    return Address(VarType[match.group(1)], int(match.group(2)))


def parse_range(text: str) -> tuple[VarType, int, int]:
    """``"B010-B019"`` (or ``"B010"``) -> (VarType.B, 10, 10)."""
    first, sep, last = text.partition("-")
    start = parse_address(first)
    if not sep:
        return start.var, start.index, 1
    stop = parse_address(last) if not last.strip().isdigit() else Address(start.var, int(last))
    if stop.var is not start.var:
        raise InvalidRequest(f"{text!r}: both ends of a range must be the same type")
    if stop.index < start.index:
        raise InvalidRequest(f"{text!r}: the range ends before it starts")
    return start.var, start.index, stop.index - start.index + 1


# --------------------------------------------------------------------------- I/O areas (§8)

@dataclass(frozen=True)
class IOArea:
    """A contiguous range of I/O bytes (instance = logical signal number ÷ 10)."""

    name: str
    first: int
    last: int
    writable: bool = False

    def __contains__(self, byte: int) -> bool:
        return self.first <= byte <= self.last


def _areas(rows: list[tuple[str, int, int, bool]]) -> tuple[IOArea, ...]:
    return tuple(IOArea(*row) for row in rows)


#: I/O byte ranges per controller family (§8, corrected 2026-12-14). FS100 has its own column
#: (network input 2501-2628, pseudo input 8201-8220: two FS100 field reports agree).
IO_AREAS: dict[str, tuple[IOArea, ...]] = {
    "yrc1000": _areas([
        ("general input", 1, 512, False), ("general output", 1001, 1512, False),
        ("external input", 2001, 2128, False), ("network input", 2701, 2956, True),
        ("external output", 3001, 3128, False), ("network output", 3701, 3956, False),
        ("specific input", 4001, 4256, False), ("specific output", 5001, 5512, False),
        ("interface panel input", 6001, 6064, False), ("auxiliary relay", 7001, 7999, False),
        ("control status", 8001, 8512, False), ("pseudo input", 8701, 8720, False),
    ]),
    "fs100": _areas([
        ("general input", 1, 128, False), ("general output", 1001, 1128, False),
        ("external input", 2001, 2127, False), ("network input", 2501, 2628, True),
        ("external output", 3001, 3128, False), ("network output", 3501, 3628, False),
        ("specific input", 4001, 4160, False), ("specific output", 5001, 5200, False),
        ("interface panel input", 6001, 6064, False), ("auxiliary relay", 7001, 7999, False),
        ("control status", 8001, 8064, False), ("pseudo input", 8201, 8220, False),
    ]),
    "dx100": _areas([
        ("general input", 1, 256, False), ("general output", 1001, 1256, False),
        ("external input", 2001, 2256, False), ("network input", 2501, 2756, True),
        ("external output", 3001, 3256, False), ("network output", 3501, 3756, False),
        ("specific input", 4001, 4160, False), ("specific output", 5001, 5200, False),
        ("interface panel input", 6001, 6064, False), ("auxiliary relay", 7001, 7999, False),
        ("control status", 8001, 8064, False), ("pseudo input", 8201, 8220, False),
    ]),
}
# DX200: no table is available verbatim; the YRC1000 column is assumed (underautomation puts its
# network and pseudo inputs there) and marked unknown [?].
IO_AREAS["yrc1000micro"] = IO_AREAS["dx200"] = IO_AREAS["yrc1000"]
#: Models whose I/O table is a guess: show it as such (§8).
IO_TABLE_UNKNOWN = frozenset({"dx200"})


def io_areas(model: str = "yrc1000") -> tuple[IOArea, ...]:
    return IO_AREAS.get(model.lower(), IO_AREAS["yrc1000"])


def io_table_known(model: str) -> bool:
    """False for a model whose I/O table is assumed (DX200) or not known at all."""
    return model.lower() in IO_AREAS and model.lower() not in IO_TABLE_UNKNOWN


def remote_select_signal(model: str = "yrc1000") -> str:
    """The pendant number of CMD REMOTE SEL, bit 5 of the first pseudo-input byte (§8):
    #82015 on DX100/FS100, #87015 on YRC1000-class tables (byte 8201 is control status there)."""
    pseudo = next(area for area in io_areas(model) if area.name == "pseudo input")
    return f"#{pseudo.first * 10 + 5:05d}"


def io_area_of(byte: int, model: str = "yrc1000") -> IOArea | None:
    for area in io_areas(model):
        if byte in area:
            return area
    return None


def io_signals(byte: int) -> tuple[str, ...]:
    """The pendant numbers of the 8 signals in an I/O byte, lowest bit first: byte 1001 -> #10010..#10017."""
    return tuple(f"#{byte * 10 + bit:05d}" for bit in range(8))
