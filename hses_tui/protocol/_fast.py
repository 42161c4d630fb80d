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
