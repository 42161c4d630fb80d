"""Alarms (0x70, 0x71, 0x30A, 0x30B; PROTOCOL.md §4.5, §5.1, §5.2): a record and the history classes."""

from __future__ import annotations

import struct
from dataclasses import dataclass, field
from enum import IntEnum

from ._fast import remember, trusted
from .errors import ProtocolError
from .text import DEFAULT_ENCODING, Text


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
        key = (data, encoding) if type(data) is bytes and cls is Alarm else None
        if key is not None:
            seen = _SEEN.get(key)  # the same answer as before: its value (_fast.remember)
            if seen is not None:
                return seen
            return remember(_SEEN, key, cls._decode(data, encoding))
        return cls._decode(bytes(data), encoding)

    @classmethod
    def _decode(cls, data: bytes, encoding: str) -> "Alarm":
        if len(data) not in (cls.SIZE, cls.DETAIL_SIZE):
            raise ProtocolError(f"alarm: expected 60 or 268 bytes of data, got {len(data)}")
        code, sub, kind = struct.unpack_from("<III", data)
        time = Text.from_field(data[12:28], encoding)
        name = Text.from_field(data[28:60], encoding)
        # Fields already checked: no frozen __init__ (the dashboard reads an alarm slot each round).
        if len(data) == cls.SIZE:
            return trusted(cls, {"code": code, "data": sub, "type": kind, "time": time, "name": name,
                                 "sub_code_info": None, "sub_code_data": None, "sub_code_reverse": None})
        return trusted(cls, {"code": code, "data": sub, "type": kind, "time": time, "name": name,
                             "sub_code_info": Text.from_field(data[60:76], encoding),
                             "sub_code_data": Text.from_field(data[76:172], encoding),
                             "sub_code_reverse": Text.from_field(data[172:268], encoding)})

    def encode(self) -> bytes:
        out = struct.pack("<III", self.code, self.data, self.type) + self.time.field(16) + self.name.field(32)
        if self.sub_code_info is not None:
            out += (self.sub_code_info.field(16) + (self.sub_code_data or Text(b"")).field(96)
                    + (self.sub_code_reverse or Text(b"")).field(96))
        return out


_SEEN: dict[tuple[bytes, str], Alarm] = {}
