"""JBI (INFORM) text with colours, for the job listing and the Files preview (FILES.md, PROTOCOL.md §9.5).

A small lexer of our own: Rich has no INFORM grammar and Pygments (Rich's Syntax) has none either.
What it marks: the file's section lines (``/JOB``, ``//INST``, ``///DATE``), the instruction word
(MOVJ, CALL, IF...), comments (``'``), labels (``*LOOP``), job names (``JOB:WELD-A01``), taught
points (``C00001``), variables (``B010``, ``LP001``), tags (``VJ=``) and numbers. Text only gets
styles: every character of the file is kept, so what is shown is what the controller holds.
"""

from __future__ import annotations

import re

from rich.text import Text

#: theme-free styles (colour is a second signal only: the words are all there without it).
STYLES = {"section": "dim", "instruction": "bold", "comment": "italic dim", "label": "bold underline",
          "job": "bold cyan", "point": "green", "variable": "magenta", "tag": "yellow", "number": "cyan"}

_TOKENS = re.compile(
    r"(?P<job>\bJOB:[^\s,()]+)"
    r"|(?P<point>\b(?:C|BC|EC)\d{4,5}\b)"
    r"|(?P<variable>\bL?(?:B|I|D|R|S|P|BP|EX)\d{3,5}\b|\b(?:IN|OT|IG|OG|SIN|SOUT)#\(\d+\))"
    r"|(?P<tag>\b[A-Z][A-Z0-9]*=)"
    r"|(?P<number>(?<![\w.])-?\d+(?:\.\d+)?\b)")


def line_text(line: str) -> Text:
    """One line of a JBI file, styled."""
    text = Text(line)
    stripped = line.lstrip()
    start = len(line) - len(stripped)
    if stripped.startswith("/"):
        text.stylize(STYLES["section"])
        return text
    if stripped.startswith("'"):
        text.stylize(STYLES["comment"])
        return text
    if stripped.startswith("*"):
        text.stylize(STYLES["label"])
        return text
    word = re.match(r"[A-Z][A-Z0-9$]*", stripped)
    if word:
        text.stylize(STYLES["instruction"], start, start + word.end())
    for match in _TOKENS.finditer(line, start + (word.end() if word else 0)):
        text.stylize(STYLES[match.lastgroup or "number"], match.start(), match.end())
    return text


def file_text(content: str) -> Text:
    """A whole file, one styled line after another (line breaks normalised to \\n)."""
    lines = content.replace("\r\n", "\n").replace("\r", "\n").rstrip("\n").split("\n")
    return Text("\n").join(line_text(line) for line in lines)
