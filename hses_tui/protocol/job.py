"""The executing job (0x73, PROTOCOL.md §5.4)."""

from __future__ import annotations

import struct
from dataclasses import dataclass

from ._fast import remember, trusted
from .text import DEFAULT_ENCODING, Text
from .values import _need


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
        key = (data, encoding) if type(data) is bytes and cls is JobInfo else None
        if key is not None:
            seen = _SEEN.get(key)  # the same answer as before: its value (_fast.remember)
            if seen is not None:
                return seen
        data = _need(data, 44, "job information")
        line, step, speed = struct.unpack_from("<III", data, 32)
        # Fields already checked (sizes, a struct of matching widths): no frozen __init__ (bench 2).
        job = trusted(cls, {"name": Text.from_field(data[:32], encoding), "line": line, "step": step,
                            "speed_override_raw": speed})
        return job if key is None else remember(_SEEN, key, job)

    def encode(self) -> bytes:
        return self.name.field(32) + struct.pack("<III", self.line, self.step, self.speed_override_raw)


_SEEN: dict[tuple[bytes, str], JobInfo] = {}
