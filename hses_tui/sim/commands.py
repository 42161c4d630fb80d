"""The command table: which services, instances and attributes each robot command accepts (§5.0)."""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

from .refusal import SIZE_ERROR, Refusal

if TYPE_CHECKING:
    from hses_tui.protocol import RequestPacket

    from .simulator import Simulator

GET_ALL, SET_ALL, GET_SINGLE, SET_SINGLE, READ_PLURAL, WRITE_PLURAL = 0x01, 0x02, 0x0E, 0x10, 0x33, 0x34

Handler = Callable[["Simulator", "RequestPacket"], bytes]
InstanceCheck = Callable[["Simulator", int], bool]
AttributeCheck = Callable[[int, int], bool]  # (service, attribute) -> allowed


@dataclass(frozen=True)
class Spec:
    """One robot command: the checks of §11.1 steps 9-11 and the handler doing steps 12-15."""

    services: frozenset[int]
    instance_ok: InstanceCheck
    attribute_ok: AttributeCheck
    handler: Handler
    kind: str = "read"  # "read", "write" or "control" (duplicates policy, counters)


def spec(services: tuple[int, ...], instance_ok: InstanceCheck, attribute_ok: AttributeCheck, handler: Handler,
         kind: str = "read") -> Spec:
    return Spec(frozenset(services), instance_ok, attribute_ok, handler, kind)


# -- attribute rules ---------------------------------------------------------------------------------

def all_or_single(elements: int) -> AttributeCheck:
    """Attribute 0 with 0x01/0x02 (whole record), 1..elements with 0x0E/0x10 (one element)."""
    def check(service: int, attribute: int) -> bool:
        if service in (GET_ALL, SET_ALL):
            return attribute == 0
        return 1 <= attribute <= elements
    return check


def lenient_scalar(service: int, attribute: int) -> bool:
    """B/I/D/R/S: attribute 0 or 1 with any read/write service (§2 lenience)."""
    return attribute in (0, 1)


def fixed(value: int) -> AttributeCheck:
    def check(service: int, attribute: int) -> bool:
        return attribute == value
    return check


def one_or_all(service: int, attribute: int) -> bool:
    """0x0411/0x0413: attribute 1 with 0x0E or 0x01 (yrcom), 0 with 0x01 tolerated."""
    return attribute == 1 or (attribute == 0 and service == GET_ALL)


def any_instance(sim: "Simulator", instance: int) -> bool:
    return True


def instances(*ranges: tuple[int, int]) -> InstanceCheck:
    def check(sim: "Simulator", instance: int) -> bool:
        return any(lo <= instance <= hi for lo, hi in ranges)
    return check


# -- payload helpers ---------------------------------------------------------------------------------

def need_size(data: bytes, size: int) -> None:
    if len(data) != size:
        raise Refusal(SIZE_ERROR)


def uint32(data: bytes) -> int:
    """The 4-byte control value of 0x82-0x86 (§5.14-5.18)."""
    need_size(data, 4)
    return struct.unpack("<I", data)[0]


def int32s(values: list[int] | tuple[int, ...]) -> bytes:
    return struct.pack(f"<{len(values)}i", *values)


def pick(record: bytes, service: int, attribute: int, widths: tuple[int, ...]) -> bytes:
    """Get-all: the whole record; get-single: the element ``attribute`` (1-based) of ``widths``."""
    if service in (GET_ALL, SET_ALL) or attribute == 0:
        return record
    start = sum(widths[: attribute - 1])
    return record[start:start + widths[attribute - 1]]
