"""Position records: current position, P, BP and EX variables (PROTOCOL.md §4.2-§4.4)."""

from __future__ import annotations

import struct
from dataclasses import dataclass, field
from enum import IntEnum

from ._fast import remember, trusted
from .encoding import DEFAULT_ENCODING
from .errors import InvalidRequest, ProtocolError
from .values import _need

_POSITION = struct.Struct("<13i")


class Frame(IntEnum):
    """Data type of a position record. Beware: move commands number USER/TOOL the other way round (§4.2)."""

    PULSE = 0
    BASE = 16
    ROBOT = 17
    TOOL = 18
    USER = 19

    @property
    def cartesian(self) -> bool:
        return self is not Frame.PULSE


_FRAMES = {frame.value: frame for frame in Frame}

_FIGURE_BITS = ("back", "lower_arm", "no_flip", "r_ge_180", "t_ge_180", "s_ge_180", "redundant_back",
                "use_stored_figure")
_FIGURE_WORDS = (("front", "back"), ("upper arm", "lower arm"), ("flip", "no flip"), ("R<180", "R>=180"),
                 ("T<180", "T>=180"), ("S<180", "S>=180"))


class Figure(int):
    """Figure (posture, "type") bits of a cartesian position (§4.3)."""

    def bits(self) -> dict[str, bool]:
        return {name: bool(self >> i & 1) for i, name in enumerate(_FIGURE_BITS)}

    def describe(self) -> str:
        """The posture in the pendant's words, e.g. "front, upper arm, no flip"."""
        words = [pair[self >> i & 1] for i, pair in enumerate(_FIGURE_WORDS)]
        return ", ".join(words[:3]) + ("; " + " ".join(words[3:]) if self & 0x38 else "")


def _scale(frame: Frame, axis: int) -> tuple[float, str]:
    if not frame.cartesian:
        return 1.0, "pulse"
    return (0.001, "mm") if axis < 3 else (0.0001, "deg")


@dataclass(frozen=True)
class Position:
    """A robot position record: current position (0x75) or a P variable (0x7F). Raw counts kept."""

    frame: Frame
    axes: tuple[int, ...]
    figure: Figure = Figure(0)
    tool: int = 0
    user_frame: int = 0
    extended_figure: int = 0
    #: Axes the answer carried (44-52-byte answers, §4.2); ``axis(i)`` is None beyond them.
    received: int = field(default=8, compare=False)

    SIZE = 52

    def __post_init__(self) -> None:
        object.__setattr__(self, "frame", Frame(self.frame))
        object.__setattr__(self, "figure", Figure(self.figure))
        axes = tuple(int(a) for a in self.axes)
        if len(axes) > 8:
            raise InvalidRequest("a position has at most 8 axes")
        object.__setattr__(self, "axes", axes + (0,) * (8 - len(axes)))

    @classmethod
    def decode(cls, data: bytes, encoding: str = DEFAULT_ENCODING) -> "Position":
        key = data if type(data) is bytes and cls is Position else None
        if key is not None:
            seen = _SEEN.get(key)  # the same answer as before (a still robot): its value
            if seen is not None:
                return seen
        # Accept 44-52 bytes: some controllers omit axes 7/8 (§4.2).
        data = _need(data, 52, "position", at_least=44)
        if len(data) % 4:
            raise ProtocolError(f"position: {len(data)} bytes is not a whole number of int32")
        words = _POSITION.unpack(data) if len(data) == 52 else struct.unpack(f"<{len(data) // 4}i", data)
        frame = _FRAMES.get(words[0])
        if frame is None:
            raise ProtocolError(f"position: unknown data type {words[0]}")
        axes = words[5:]
        if len(axes) < 8:
            axes += (0,) * (8 - len(axes))
        # What __post_init__ would normalise is already normal: Frame, Figure, 8 ints.
        fields_ = {"frame": frame, "axes": axes, "figure": Figure(words[1] & 0xFFFFFFFF),
                   "tool": words[2], "user_frame": words[3], "extended_figure": words[4]}
        if len(words) < 13:
            fields_["received"] = len(words) - 5
        position = trusted(cls, fields_)
        return position if key is None else remember(_SEEN, key, position)

    def axis(self, index: int) -> int | None:
        """Raw axis ``index`` (0-based), or None when the answer did not carry it."""
        return self.axes[index] if index < self.received else None

    @property
    def frame_label(self) -> str:
        """The frame with its raw data-type number: "TOOL (type 18)". Sources disagree on 18/19
        (§4.2: Yaskawa's dissector has 18 = user, 19 = tool), so the number is always shown."""
        return f"{self.frame.name} (type {int(self.frame)})"

    def encode(self) -> bytes:
        return struct.pack("<13i", int(self.frame), int(self.figure), self.tool, self.user_frame,
                           self.extended_figure, *self.axes)

    def values(self) -> tuple[float, ...]:
        """Axis values in display units: mm and degrees for cartesian data, pulses otherwise."""
        return tuple(raw * _scale(self.frame, i)[0] for i, raw in enumerate(self.axes))

    def unit(self, axis: int) -> str:
        return _scale(self.frame, axis)[1]

    def with_values(self, values: "tuple[float, ...] | list[float]") -> "Position":
        """A copy with axes given in display units (mm / deg / pulse), rounded to raw counts."""
        raw = tuple(round(v / _scale(self.frame, i)[0]) for i, v in enumerate(values))
        return Position(self.frame, raw, self.figure, self.tool, self.user_frame, self.extended_figure)


_SEEN: dict[bytes, Position] = {}  # Position.decode's values by their data bytes (_fast.remember)


@dataclass(frozen=True)
class BasePosition:
    """A base-axis (BP) or station (EX) position variable: data type + 8 axes (§4.4)."""

    frame: Frame
    axes: tuple[int, ...]

    SIZE = 36

    def __post_init__(self) -> None:
        object.__setattr__(self, "frame", Frame(self.frame))
        axes = tuple(int(a) for a in self.axes)
        if len(axes) > 8:
            raise InvalidRequest("a base/station position has at most 8 axes")
        object.__setattr__(self, "axes", axes + (0,) * (8 - len(axes)))

    @classmethod
    def decode(cls, data: bytes, encoding: str = DEFAULT_ENCODING) -> "BasePosition":
        words = struct.unpack("<9i", _need(data, 36, "base/station position"))
        try:
            frame = Frame(words[0])
        except ValueError:
            raise ProtocolError(f"base/station position: unknown data type {words[0]}") from None
        return cls(frame, words[1:])

    def encode(self) -> bytes:
        return struct.pack("<9i", int(self.frame), *self.axes)

    def values(self) -> tuple[float, ...]:
        # BP in base coordinates is in µm like X/Y/Z (§4.4).
        scale = 0.001 if self.frame.cartesian else 1.0
        return tuple(a * scale for a in self.axes)
