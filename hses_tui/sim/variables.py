"""Variables, registers and I/O: single commands 0x78-0x81, 0x8C and plural 0x300-0x30C (§4.6, §5.9-5.13, §6)."""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from .commands import (GET_ALL, GET_SINGLE, READ_PLURAL, SET_ALL, SET_SINGLE, WRITE_PLURAL, Spec, all_or_single,
                       fixed, lenient_scalar, spec)
from .refusal import RANGE_ERROR, SIZE_ERROR, Refusal, bad_instance
from .state import PLAY, address, fit

if TYPE_CHECKING:
    from hses_tui.protocol import RequestPacket

    from .simulator import Simulator

READS = (GET_SINGLE, GET_ALL)
WRITES = (SET_SINGLE, SET_ALL)


@dataclass(frozen=True)
class VarKind:
    """How one variable type sits on the wire."""

    name: str
    fmt: str  # struct format of one scalar element ("" for S / positions)
    width: int  # native element width
    max_plural: int
    even: bool = False  # plural counts must be even (B, I/O)


KINDS = {
    "B": VarKind("B", "<B", 1, 474, even=True),
    "I": VarKind("I", "<h", 2, 237),
    "D": VarKind("D", "<i", 4, 118),
    "R": VarKind("R", "<f", 4, 118),
    "S": VarKind("S", "", 16, 29),
    "S32": VarKind("S", "", 32, 14),
    "P": VarKind("P", "", 52, 9),
    "BP": VarKind("BP", "", 36, 13),
    "EX": VarKind("EX", "", 36, 13),
    "M": VarKind("M", "<H", 2, 237),
    "IO": VarKind("IO", "<B", 1, 474, even=True),
}


# -- table access ---------------------------------------------------------------------------------------

def _count(sim: "Simulator", kind: VarKind) -> int:
    return sim.state.count(kind.name)


def _index_ok(kind: VarKind):  # noqa: ANN202
    def check(sim: "Simulator", instance: int) -> bool:
        if kind.name == "IO":
            return sim.state.profile.io_area(instance) is not None
        return 0 <= instance < _count(sim, kind)
    return check


def encode_element(sim: "Simulator", kind: VarKind, index: int) -> bytes:
    """One element in its wire form; B001 for an untaught position variable (§5.12)."""
    st = sim.state
    if kind.name == "IO":
        return struct.pack("<B", st.io.get(index, 0))
    value = st.get_variable(kind.name, index)
    if kind.name == "S":
        return fit(value, kind.width)
    if kind.name in ("P", "BP", "EX"):
        if value is None:
            if sim.config.undefined_position_error is not None:
                raise Refusal(sim.config.undefined_position_error)
            value = (0,) * (kind.width // 4)
        return struct.pack(f"<{kind.width // 4}i", *value)
    return struct.pack(kind.fmt, value)


def decode_element(sim: "Simulator", kind: VarKind, data: bytes) -> Any:
    """Wire bytes of one element -> the stored value (range-checked)."""
    if kind.name == "S":
        return data.rstrip(b"\x00")
    if kind.name in ("P", "BP", "EX"):
        values = struct.unpack(f"<{kind.width // 4}i", data)
        frames = {"P": (0, 16, 17, 18, 19), "BP": (0, 16), "EX": (0,)}[kind.name]
        if values[0] not in frames:
            raise Refusal(RANGE_ERROR)
        return values
    return struct.unpack(kind.fmt, data)[0]


def _check_writable(sim: "Simulator", kind: VarKind, first: int, count: int) -> None:
    """Network input only for I/O, registers 0-559 (§5.9, §5.10), then the mode preconditions."""
    cfg = sim.config
    if kind.name == "IO":
        area = sim.state.profile.io_area(first)
        writable = area is not None and (area.writable or (area.pseudo and cfg.pseudo_input_writable))
        if not writable:
            raise Refusal(cfg.readonly_write_error)
    elif kind.name == "M" and first + count - 1 > 559:
        raise Refusal(cfg.readonly_write_error)
    st = sim.state
    if cfg.writes_need_remote and not st.remote:
        raise Refusal(0x2100)
    if not cfg.writes_in_play and st.mode == PLAY:
        raise Refusal(0x2080)


def _store(sim: "Simulator", kind: VarKind, index: int, value: Any) -> None:
    st = sim.state
    if kind.name == "IO":
        st.io[index] = value
    else:
        st.set_variable(kind.name, index, value)
    sim.counters.writes.append((address(kind.name, index), value))


# -- single-element commands -----------------------------------------------------------------------------

def _scalar_payload(kind: VarKind, data: bytes) -> bytes:
    """§4.6 lenience: native width up to 4 bytes (low bytes used); S shorter than its field is padded."""
    if kind.name == "S":
        if not 1 <= len(data) <= kind.width:
            raise Refusal(SIZE_ERROR)
        return data.ljust(kind.width, b"\x00")
    if not kind.width <= len(data) <= max(4, kind.width):
        raise Refusal(SIZE_ERROR)
    return data[: kind.width]


def scalar_handler(kind: VarKind):  # noqa: ANN201
    def handle(sim: "Simulator", req: "RequestPacket") -> bytes:
        if req.service in READS:
            if req.data:
                raise Refusal(SIZE_ERROR)
            return encode_element(sim, kind, req.instance)
        payload = _scalar_payload(kind, req.data)
        value = decode_element(sim, kind, payload)
        _check_writable(sim, kind, req.instance, 1)
        _store(sim, kind, req.instance, value)
        return b""
    return handle


def position_handler(kind: VarKind):  # noqa: ANN201
    """P / BP / EX: whole record with 0x01/0x02, one 4-byte element with 0x0E/0x10 (§5.12, §5.13)."""
    words = kind.width // 4

    def handle(sim: "Simulator", req: "RequestPacket") -> bytes:
        st = sim.state
        if req.service in READS:
            if req.data:
                raise Refusal(SIZE_ERROR)
            record = encode_element(sim, kind, req.instance)
            if req.service == GET_SINGLE:
                return record[(req.attribute - 1) * 4: req.attribute * 4]
            return record
        if req.service == SET_ALL:
            if len(req.data) != kind.width:
                raise Refusal(SIZE_ERROR)
            value = decode_element(sim, kind, req.data)
        else:
            if len(req.data) != 4:
                raise Refusal(SIZE_ERROR)
            old = st.get_variable(kind.name, req.instance) or (0,) * words
            new = list(old)
            new[req.attribute - 1] = struct.unpack("<i", req.data)[0]
            value = decode_element(sim, kind, struct.pack(f"<{words}i", *new))
        _check_writable(sim, kind, req.instance, 1)
        _store(sim, kind, req.instance, value)
        return b""
    return handle


# -- plural commands (§6) -----------------------------------------------------------------------------------

def plural_handler(kind: VarKind):  # noqa: ANN201
    def handle(sim: "Simulator", req: "RequestPacket") -> bytes:
        cfg = sim.config
        if len(req.data) < 4:
            raise Refusal(SIZE_ERROR)
        count = struct.unpack_from("<I", req.data)[0]
        if count == 0 or count > kind.max_plural or (kind.even and count % 2):
            raise Refusal(cfg.plural_count_error)
        first, last = req.instance, req.instance + count - 1
        if kind.name == "IO":
            area = sim.state.profile.io_area(first)
            if area is None or last not in area:  # a plural I/O range may not cross areas [?]
                raise bad_instance(cfg)
        elif last >= _count(sim, kind):
            raise bad_instance(cfg)
        if req.service == READ_PLURAL:
            if len(req.data) != 4:
                raise Refusal(SIZE_ERROR)
            if kind.fmt and kind.name != "IO":  # numeric tables: one struct call (bench: bulk reads)
                table = sim.state._table(kind.name)
                return req.data[:4] + struct.pack(f"<{count}{kind.fmt[1]}", *table[first:last + 1])
            return req.data[:4] + b"".join(encode_element(sim, kind, i) for i in range(first, last + 1))
        if len(req.data) != 4 + count * kind.width:
            raise Refusal(SIZE_ERROR)
        body = req.data[4:]
        values = [decode_element(sim, kind, body[n * kind.width:(n + 1) * kind.width]) for n in range(count)]
        _check_writable(sim, kind, first, count)
        for n, value in enumerate(values):
            _store(sim, kind, first + n, value)
        return req.data[:4] if cfg.plural_write_echo else b""
    return handle


def commands(sim: "Simulator") -> dict[int, Spec]:
    prof = sim.state.profile
    scalar_services = READS + WRITES
    table: dict[int, Spec] = {
        0x78: spec((GET_SINGLE, SET_SINGLE), _index_ok(KINDS["IO"]), fixed(1), scalar_handler(KINDS["IO"]), "write"),
        0x79: spec((GET_SINGLE, SET_SINGLE), _index_ok(KINDS["M"]), fixed(1), scalar_handler(KINDS["M"]), "write"),
    }
    for command, key in ((0x7A, "B"), (0x7B, "I"), (0x7C, "D"), (0x7D, "R"), (0x7E, "S")):
        table[command] = spec(scalar_services, _index_ok(KINDS[key]), lenient_scalar, scalar_handler(KINDS[key]),
                              "write")
    p_services = (GET_ALL, SET_ALL) + ((GET_SINGLE, SET_SINGLE) if sim.config.p_element_access else ())
    table[0x7F] = spec(p_services, _index_ok(KINDS["P"]), all_or_single(13), position_handler(KINDS["P"]), "write")
    table[0x80] = spec(scalar_services, _index_ok(KINDS["BP"]), all_or_single(9), position_handler(KINDS["BP"]),
                       "write")
    table[0x81] = spec(scalar_services, _index_ok(KINDS["EX"]), all_or_single(9), position_handler(KINDS["EX"]),
                       "write")
    plural = (READ_PLURAL, WRITE_PLURAL)
    for command, key in ((0x300, "IO"), (0x301, "M"), (0x302, "B"), (0x303, "I"), (0x304, "D"), (0x305, "R"),
                         (0x306, "S"), (0x307, "P"), (0x308, "BP"), (0x309, "EX")):
        table[command] = spec(plural, _index_ok(KINDS[key]), fixed(0), plural_handler(KINDS[key]), "write")
    if prof.s32:
        table[0x8C] = spec(scalar_services, _index_ok(KINDS["S32"]), lenient_scalar, scalar_handler(KINDS["S32"]),
                           "write")
        table[0x30C] = spec(plural, _index_ok(KINDS["S32"]), fixed(0), plural_handler(KINDS["S32"]), "write")
    return table
