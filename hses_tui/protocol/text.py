"""Text fields: controller bytes kept as they came, decoded for display (PROTOCOL.md §4.1).

The controller sends text in the pendant's language (Shift-JIS on Japanese pendants, ASCII otherwise).
We never re-encode what the controller sent: the raw bytes travel with the decoded text.
"""

from __future__ import annotations

import codecs
from dataclasses import dataclass

from .errors import InvalidRequest

DEFAULT_ENCODING = "cp932"  # Shift-JIS as Windows and the pendant use it (superset of shift_jis)

# Control characters from the controller must never reach a terminal as such: an ESC sequence in
# an alarm name could retitle, clear or reprogram the operator's terminal (found by the fault
# matrix, docs/RELIABILITY.md). C0 controls show as their Unicode control pictures (ESC -> U+241B),
# DEL as U+2421, C1 controls (U+0080-U+009F, reachable via latin-1 / utf-8) as U+FFFD.
_VISIBLE = {c: 0x2400 + c for c in range(0x20)}
_VISIBLE[0x7F] = 0x2421
_VISIBLE.update({c: 0xFFFD for c in range(0x80, 0xA0)})


def check_encoding(encoding: str) -> str:
    """Return the canonical codec name, or raise InvalidRequest for an unknown one."""
    try:
        return codecs.lookup(encoding).name
    except LookupError:
        raise InvalidRequest(f"unknown text encoding {encoding!r} (try cp932, ascii, latin-1, utf-8)") from None


@dataclass(frozen=True)
class Text:
    """A text field from (or for) the controller: ``raw`` bytes up to the first NUL, and their decoding."""

    raw: bytes
    encoding: str = DEFAULT_ENCODING

    @classmethod
    def from_field(cls, field: bytes, encoding: str = DEFAULT_ENCODING) -> "Text":
        """Cut a NUL-padded fixed-width field at its first NUL (readers cut there, §4.1)."""
        field = bytes(field)
        end = field.find(b"\x00")
        return cls(field if end < 0 else field[:end], encoding)

    @classmethod
    def of(cls, text: str, encoding: str = DEFAULT_ENCODING) -> "Text":
        """Encode a string; InvalidRequest if a character has no representation in ``encoding``."""
        try:
            raw = text.encode(check_encoding(encoding))
        except UnicodeEncodeError as exc:
            bad = text[exc.start:exc.end]
            raise InvalidRequest(f"{bad!r} cannot be written in the controller's encoding ({encoding})") from None
        if b"\x00" in raw:
            raise InvalidRequest("text must not contain NUL characters")
        return cls(raw, encoding)

    @property
    def text(self) -> str:
        """The exact decoding (control characters included); bytes that do not decode become U+FFFD.
        For a terminal use ``str(text)`` / ``shown``."""
        return self.raw.decode(self.encoding, errors="replace")

    @property
    def shown(self) -> str:
        """The decoded text, safe to print: control characters become visible symbols (ESC -> ␛)."""
        return self.text.translate(_VISIBLE)

    @property
    def valid(self) -> bool:
        """False when the raw bytes are not valid in the encoding (shown with replacement marks)."""
        try:
            self.raw.decode(self.encoding)
        except UnicodeDecodeError:
            return False
        return True

    def field(self, width: int) -> bytes:
        """NUL-padded fixed-width field; InvalidRequest if the text does not fit."""
        if len(self.raw) > width:
            raise InvalidRequest(
                f"{self.text!r} is {len(self.raw)} bytes in {self.encoding}; the field holds {width}"
            )
        return self.raw.ljust(width, b"\x00")

    def __str__(self) -> str:
        return self.shown


def as_text(value: "str | Text", encoding: str) -> Text:
    """Accept either a str (encoded now) or an already-encoded Text."""
    return value if isinstance(value, Text) else Text.of(value, encoding)
