"""The one door to the screen: what a widget is given has no character that could act on a terminal.

Controller text arrives already shown (``str(Text)``, ``protocol.shown``: control, bidi, zero-width
and separator characters as visible symbols, protocol/text.py). ``safe`` applies the same rule to
everything a widget gets, keeping only the line breaks the app itself put there, so a value that
slipped past a screen still reaches the terminal as symbols, never as an ESC sequence
(guides/textual.md §3.8: Rich and Textual pass ESC, DEL and C1 through).
"""

from __future__ import annotations

from rich.text import Text

from hses_tui.protocol import shown
from hses_tui.protocol.text import unsafe_character


def _lines_shown(text: str) -> str:
    return "\n".join(shown(line) for line in text.split("\n"))


def safe(text: "Text | str") -> Text:
    """``text`` with every control character but line breaks shown as a visible symbol, styles kept."""
    if not isinstance(text, Text):
        return Text(_lines_shown(str(text)))
    plain = text.plain
    if unsafe_character(plain.replace("\n", "")) is None:
        return text
    # Rebuilt piece by piece between span edges: a visible symbol may be longer than what it replaces.
    edges = sorted({0, len(plain), *(s.start for s in text.spans), *(s.end for s in text.spans)})
    out = Text(style=text.style, justify=text.justify, overflow=text.overflow, no_wrap=text.no_wrap,
               end=text.end)
    for piece in text.divide(edges[1:-1]):
        part = Text(_lines_shown(piece.plain))
        for span in piece.spans:  # each span covers the whole piece
            part.stylize(span.style)
        out.append_text(part)
    return out


def one_line(value: object) -> Text:
    """A table cell: one line, controller text literal (never markup), line breaks shown too."""
    if isinstance(value, Text) and "\n" not in value.plain:
        return safe(value)
    return Text(shown(value.plain if isinstance(value, Text) else value))
