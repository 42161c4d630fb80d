"""Text fields: controller bytes kept as they came, decoded for display (PROTOCOL.md §4.1).

The controller sends text in the pendant's language (Shift-JIS on Japanese pendants, ASCII otherwise).
We never re-encode what the controller sent: the raw bytes travel with the decoded text.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from ._fast import trusted
from .encoding import DEFAULT_ENCODING, check_encoding
from .errors import InvalidRequest

__all__ = ["DEFAULT_ENCODING", "Shown", "Text", "as_text", "check_encoding", "shown", "unsafe_character"]

# Controller text must never act on a terminal: an ESC sequence in an alarm name could retitle, clear
# or reset the operator's terminal, a bidi override could make "MASTER" read as another name, a line
# separator could forge a second line (found by the fault matrix, docs/RELIABILITY.md). Every such
# character is shown as a visible symbol: C0 controls as their Unicode control pictures (ESC -> U+241B),
# DEL as U+2421, anything else as an escape that names it (C1 CSI -> \x9b, RLO -> \u202e). The set is
# Unicode's Cc, Cf (bidi controls and isolates, zero-width characters, BOM), Zl, Zp and Cs (lone
# surrogates); tests/test_screen_text_safety.py checks it against unicodedata.
_UNSAFE = re.compile(
    "[\x00-\x1f\x7f-\x9f\xad\u0600-\u0605\u061c\u06dd\u070f\u0890\u0891\u08e2\u180e"
    "\u200b-\u200f\u2028-\u202e\u2060-\u2064\u2066-\u206f\ud800-\udfff\ufeff\ufff9-\ufffb"
    "\U000110bd\U000110cd\U00013430-\U0001343f\U0001bca0-\U0001bca3\U0001d173-\U0001d17a"
    "\U000e0001\U000e0020-\U000e007f]")


def _visible(match: "re.Match[str]") -> str:
    c = ord(match.group())
    if c < 0x20:
        return chr(0x2400 + c)
    if c == 0x7F:
        return "\u2421"
    return f"\\x{c:02x}" if c <= 0xFF else f"\\u{c:04x}" if c <= 0xFFFF else f"\\U{c:08x}"


class Shown(str):
    """Text that is safe on a terminal: no character in it can act (move, clear, retitle, reorder).

    The one form in which controller text reaches the screen; only ``shown()`` makes one. The exact
    text stays in ``Text.text`` / ``Text.raw`` for --json and the audit log."""

    __slots__ = ()


def shown(value: object) -> Shown:
    """``value`` as display text: a ``Text`` by its decoding, anything else by ``str()``, every
    control, format and separator character replaced by a visible symbol (idempotent)."""
    if isinstance(value, Shown):
        return value
    text = value.text if isinstance(value, Text) else "" if value is None else str(value)
    return Shown(_UNSAFE.sub(_visible, text) if _UNSAFE.search(text) else text)


def unsafe_character(text: str) -> str | None:
    """The first character of ``text`` that ``shown()`` would replace, or None."""
    found = _UNSAFE.search(text)
    return found.group() if found else None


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
        # No frozen __init__ on the path of every job and alarm read (bench 2): nothing to check.
        return trusted(cls, {"raw": field if end < 0 else field[:end], "encoding": encoding})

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
    def shown(self) -> Shown:
        """The decoded text, safe to print: control characters become visible symbols (ESC -> ␛)."""
        return shown(self)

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

    def __str__(self) -> Shown:
        return shown(self)


def as_text(value: "str | Text", encoding: str) -> Text:
    """Accept either a str (encoded now) or an already-encoded Text."""
    return value if isinstance(value, Text) else Text.of(value, encoding)
