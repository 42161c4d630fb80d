"""Variable, register and I/O commands, single and plural (PROTOCOL.md §5.9-§5.13, §5.24, §6)."""

from __future__ import annotations

import struct
from functools import partial
from typing import Any, Callable, Sequence

from .errors import InvalidRequest, ProtocolError
from .framing import MAX_DATA, Service
from .monitoring import _reused
from .operation import Kind, Operation, no_data, plural_write_count
from .text import DEFAULT_ENCODING, check_encoding
from .variables import Address, VarType

_REGISTER_WRITABLE = 559  # M000-M559 (§5.10)


def _label(var: VarType, index: int) -> str:
    return str(Address(var, index))


def _check_index(var: VarType, index: int, limit: int | None) -> None:
    if isinstance(index, bool) or not isinstance(index, int) or index < 0:
        raise InvalidRequest(f"{var.prefix} numbers are whole numbers from 0")
    if index > 0xFFFF:
        raise InvalidRequest(f"{var.prefix}{index} is out of range")
    if limit is not None and index >= limit:
        raise InvalidRequest(f"{_label(var, index)} is out of range ({var.prefix} has {limit} on this controller)")


def _check_writable(var: VarType, start: int, count: int) -> None:
    if var is VarType.M and start + count - 1 > _REGISTER_WRITABLE:
        raise InvalidRequest("registers above M559 are read-only over HSES")


def _single_layout(var: VarType) -> tuple[int, Service, Service]:
    """(attribute, read service, write service) of the single-element command of ``var``."""
    if var.positional:
        return 0, Service.GET_ALL, Service.SET_ALL  # whole 52/36-byte record (§5.12, §5.13)
    return 1, Service.GET_SINGLE, Service.SET_SINGLE


@_reused
def read_variable(var: VarType, index: int, *, s_width: int = 16, encoding: str = DEFAULT_ENCODING,
                  limit: int | None = None) -> Operation[Any]:
    """Read one variable, register (M) or I/O byte (IO)."""
    _check_index(var, index, limit)
    encoding = check_encoding(encoding)
    attribute, service, _ = _single_layout(var)
    return Operation(var.single_command(s_width), index, attribute, service, b"", Kind.READ,
                     f"read {_label(var, index)}", partial(var.unpack, s_width=s_width, encoding=encoding))


def write_variable(var: VarType, index: int, value: Any, *, s_width: int = 16, encoding: str = DEFAULT_ENCODING,
                   limit: int | None = None, slot_width: int | None = None) -> Operation[None]:
    """Write one variable, register or network-input byte; the value is validated here, before sending.

    ``slot_width=4`` pads a B/I/M/IO value into a 4-byte slot as some clients do (§4.6); native width otherwise.
    """
    _check_index(var, index, limit)
    _check_writable(var, index, 1)
    payload = var.pack(value, s_width, check_encoding(encoding))
    if slot_width is not None:
        if slot_width < len(payload) or slot_width > 4:
            raise InvalidRequest("a slot is the native width up to 4 bytes")
        payload = payload.ljust(slot_width, b"\x00")
    attribute, _, service = _single_layout(var)
    return Operation(var.single_command(s_width), index, attribute, service, payload, Kind.WRITE,
                     f"write {_label(var, index)}", no_data)


def _check_plural(var: VarType, start: int, count: int, s_width: int, limit: int | None) -> None:
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise InvalidRequest("a plural command needs a count of at least 1")
    if count > var.max_plural(s_width):
        raise InvalidRequest(f"{count} {var.prefix} values do not fit one datagram (max {var.max_plural(s_width)})")
    if var.even_counts and count % 2:
        raise InvalidRequest(f"plural {var.prefix} transfers need an even count (§6)")
    _check_index(var, start, limit)
    _check_index(var, start + count - 1, limit)


def _decode_plural(data: bytes, var: VarType, count: int, s_width: int, encoding: str) -> list[Any]:
    width = var.width(s_width)
    if len(data) != 4 + count * width:
        raise ProtocolError(f"plural {var.prefix} answer: expected {4 + count * width} bytes, got {len(data)}")
    (echo,) = struct.unpack_from("<I", data)
    if echo != count:
        raise ProtocolError(f"plural {var.prefix} answer carries {echo} values, {count} were asked")
    return [var.unpack(data[4 + i * width:4 + (i + 1) * width], s_width, encoding) for i in range(count)]


# Struct codes of the whole-number and real variables (as in VarType.unpack).
_SCALAR_CODES = {VarType.I: "h", VarType.M: "H", VarType.D: "i", VarType.R: "f"}


def _plural_decoder(var: VarType, count: int, s_width: int, encoding: str) -> Callable[[bytes], list[Any]]:
    """The decoder of one plural read's answer. For scalars the count and every value come out of
    one unpack (B and I/O bytes are the data itself), not one call per value: a plural answer of
    100 values costs about what one value does (bench/RESULTS.md, issue 14)."""
    code = _SCALAR_CODES.get(var)
    if code is None and var is not VarType.B and var is not VarType.IO:
        return partial(_decode_plural, var=var, count=count, s_width=s_width, encoding=encoding)
    size = 4 + count * var.width(s_width)

    def misfit(data: bytes, echo: int | None) -> ProtocolError:
        if len(data) != size:
            return ProtocolError(f"plural {var.prefix} answer: expected {size} bytes, got {len(data)}")
        return ProtocolError(f"plural {var.prefix} answer carries {echo} values, {count} were asked")

    if code is None:
        echo_of = struct.Struct("<I").unpack_from

        def decode_bytes(data: bytes) -> list[int]:
            if len(data) != size or echo_of(data)[0] != count:
                raise misfit(data, echo_of(data)[0] if len(data) >= 4 else None)
            return list(data[4:])
        return decode_bytes
    unpack = struct.Struct(f"<I{count}{code}").unpack

    def decode_values(data: bytes) -> list[Any]:
        if len(data) != size:
            raise misfit(data, None)
        echo, *values = unpack(data)
        if echo != count:
            raise misfit(data, echo)
        return values
    return decode_values


@_reused
def read_plural(var: VarType, start: int, count: int, *, s_width: int = 16, encoding: str = DEFAULT_ENCODING,
                limit: int | None = None) -> Operation[list[Any]]:
    """0x300-0x30C read: ``count`` consecutive values from ``start`` in one datagram."""
    _check_plural(var, start, count, s_width, limit)
    encoding = check_encoding(encoding)
    label = f"read {_label(var, start)}-{_label(var, start + count - 1)}" if count > 1 else f"read {_label(var, start)}"
    return Operation(var.plural_command(s_width), start, 0, Service.READ_PLURAL, struct.pack("<I", count),
                     Kind.READ, label,
                     _plural_decoder(var, count, s_width, encoding))


def write_plural(var: VarType, start: int, values: Sequence[Any], *, s_width: int = 16,
                 encoding: str = DEFAULT_ENCODING, limit: int | None = None) -> Operation[int | None]:
    """0x300-0x30C write: consecutive values from ``start`` in one datagram; every value validated first."""
    count = len(values)
    _check_plural(var, start, count, s_width, limit)
    _check_writable(var, start, count)
    encoding = check_encoding(encoding)
    payload = struct.pack("<I", count) + b"".join(var.pack(v, s_width, encoding) for v in values)
    label = f"write {_label(var, start)}-{_label(var, start + count - 1)}" if count > 1 else f"write {_label(var, start)}"
    return Operation(var.plural_command(s_width), start, 0, Service.WRITE_PLURAL, payload, Kind.WRITE, label,
                     plural_write_count)


def plan_plural_reads(var: VarType, start: int, count: int, limit: int | None = None,
                      s_width: int = 16) -> list[tuple[int, int]]:
    """Split ``start``..``start+count-1`` into the fewest (first, count) plural reads that fit a datagram.

    B and I/O need even counts (§6): an odd remainder is widened by one neighbour (after the range, or
    before it at the end of the table); the caller discards the extra value. A single value needs no
    plural command at all: plan it as (start, 1) and read it with the single command.
    """
    if count < 1:
        raise InvalidRequest("nothing to read")
    limit = var.default_count if limit is None else limit
    if start < 0 or start + count > limit:
        raise InvalidRequest(f"{_label(var, start)}..{_label(var, start + count - 1)} is outside 0..{limit - 1}")
    step = var.max_plural(s_width)
    plan: list[tuple[int, int]] = []
    first, left = start, count
    while left:
        n = min(step, left)
        plan.append((first, n))
        first, left = first + n, left - n
    last_first, last_n = plan[-1]
    if var.even_counts and last_n % 2 and last_n > 1 or (var.even_counts and last_n == 1 and len(plan) > 1):
        if last_first + last_n < limit:
            plan[-1] = (last_first, last_n + 1)
        else:
            plan[-1] = (last_first - 1, last_n + 1)
    return plan


def max_payload(var: VarType, s_width: int = 16) -> int:
    """Bytes of one full plural datagram's data part (for checks against the 479-byte limit)."""
    size = 4 + var.max_plural(s_width) * var.width(s_width)
    assert size <= MAX_DATA
    return size
