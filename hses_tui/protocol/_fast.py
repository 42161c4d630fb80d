"""Construction of frozen value objects from fields a decoder has already checked (bench/codec.py).

A frozen dataclass's generated ``__init__`` sets every field through ``object.__setattr__`` and
runs ``__post_init__``; on the path of every answer that is most of the decoding cost. Filling the
instance's ``__dict__`` directly gives an equal, equally frozen object about 5x faster.
"""

from __future__ import annotations

from typing import Any, TypeVar

T = TypeVar("T")
_new = object.__new__


def trusted(cls: type[T], fields: dict[str, Any]) -> T:
    """An instance of dataclass ``cls`` holding exactly ``fields`` (already valid and normalised)."""
    obj = _new(cls)
    obj.__dict__.update(fields)
    return obj


SEEN_MAX = 256  # values kept per table; a moving robot's positions never repeat, so it is emptied


def remember(table: dict, key: Any, value: T) -> T:
    """``value`` (frozen) kept in ``table`` under ``key``, the bytes it was decoded from: a
    controller polled ten times a second answers the same bytes again and again (an idle robot's
    status, job, alarm slot, position), and equal answers then share one value, made once. A
    decoder looks ``key`` up first; decoding a value was most of a dashboard read's CPU (bench 1,
    bench 2)."""
    if len(table) >= SEEN_MAX:
        table.clear()
    table[key] = value
    return value
