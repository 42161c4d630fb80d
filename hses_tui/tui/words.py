"""Errors and controller text turned into words an operator can act on, never a traceback."""

from __future__ import annotations

from rich.text import Text

from hses_tui.protocol import shown
# The words are the session's (no Rich there), so the exporter and the TUI say the same thing.
from hses_tui.session.words import explain, reason_of, sentence

__all__ = ["literal", "sentence", "explain", "reason_of"]


def literal(value: object) -> Text:
    """Controller text (alarm, job, file names, S variables) as a literal ``Text``: markup in it
    such as ``[bold]`` is shown as typed, control characters as visible symbols (protocol/text.py):
    it can never change or break the screen."""
    return Text(shown(value))
