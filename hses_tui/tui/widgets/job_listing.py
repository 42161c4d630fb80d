"""The executing job in context: its instructions around the current line, that line marked.

Fed by the app (tui/context.py: the JBI downloaded over the file port and cached by name); a
screen places it where it has room (``classes="executing"`` is what the app feeds). It fills the
height it is given: the current line stays in view with as many lines around it as fit. The line
is marked by a ``>`` and reverse video, not by colour alone; line numbers count NOP as line 0
(context/jobs.py NUMBERING).
"""

from __future__ import annotations

from typing import Any

from rich.text import Text
from textual.widgets import Static

from ..jbi_syntax import line_text
from .tables import set_text


class JobListingView(Static):
    """``show_job(listing, line, name=..., note=..., caller=...)``; nothing known: says so."""

    # No line wraps: the header breaks between whole phrases itself (head_lines), a long
    # instruction ends in an ellipsis (Textual 8 wraps a Static's text whatever Text.no_wrap says).
    DEFAULT_CSS = """
    JobListingView { height: auto; min-height: 2; text-wrap: nowrap; text-overflow: ellipsis; }
    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("", **kwargs)
        self._job: Any = None
        self._line: int | None = None
        self._name = ""
        self._note = ""
        self._caller = ""
        self._tasks: list[str] = []

    def show_job(self, listing: Any, line: int | None, *, name: str = "", note: str = "",
                 caller: str = "", tasks: list[str] | None = None) -> None:
        self._job, self._line, self._name, self._note, self._caller = listing, line, name, note, caller
        self._tasks = list(tasks or ())
        self._render_job()

    def on_resize(self) -> None:
        self._render_job()

    @property
    def current(self) -> str:
        """The current line's text as shown ("" when none)."""
        line = self._job.line(self._line) if self._job is not None and self._line is not None else None
        return line.text if line is not None else ""

    def _rows(self, head: int = 1) -> int:
        height = self.size.height or 8
        return max(1, height - head - (1 if self._tasks else 0))

    def _phrases(self) -> list[Text]:
        """The header's phrases: the job, its caller, the line, the note."""
        phrases = [Text.assemble(("JOB ", "bold"), (self._name or "-", "bold"))]
        if self._caller:
            phrases.append(Text(f"called from {self._caller}"))
        if self._line is not None:
            total = f" of {len(self._job.lines) - 1}" if self._job is not None and self._job.lines else ""
            phrases.append(Text(f"line {self._line}{total}"))
        if self._note:
            phrases.append(Text(f"({self._note})", style="dim"))
        return phrases

    def head_lines(self) -> list[Text]:
        """The header on as few lines as the width allows, broken only between whole phrases
        ("line 3 of 13" split after "line" read as a line of its own at 120x40)."""
        width = self.size.width or 1_000
        lines: list[Text] = []
        for phrase in self._phrases():
            if lines and lines[-1].cell_len + 2 + phrase.cell_len <= width:
                lines[-1].append("  ")
                lines[-1].append_text(phrase)
            else:
                lines.append(phrase)
        return lines

    def _render_job(self) -> None:
        out = self.head_lines()
        head = len(out)
        if self._tasks:  # read when the master task's job changed, not every round
            out.append(Text("sub tasks (at job change): " + ", ".join(self._tasks), style="dim"))
        if self._job is None:
            out.append(Text("listing not available" if self._name else "no job selected", style="dim"))
        else:
            rows = self._rows(head)
            before = max(0, (rows - 1) // 2)
            around = self._job.around(self._line or 0, before, rows - 1 - before)
            if len(around) < rows and self._job.lines:  # near the start or the end: fill the height
                first = around[0].number if around else 0
                if first == 0:
                    around = self._job.lines[:rows]
                else:
                    around = self._job.lines[max(0, len(self._job.lines) - rows):]
            width = len(str(len(self._job.lines)))
            for job_line in around:
                current = job_line.number == self._line
                row = Text("> " if current else "  ", style="bold" if current else "")
                row.append(f"{job_line.number:>{width}} ", style="bold" if current else "dim")
                body = line_text(job_line.text)
                if current:
                    body.stylize("reverse")
                row.append_text(body)
                row.no_wrap, row.overflow = True, "ellipsis"
                out.append(row)
        text = Text("\n").join(out)
        text.no_wrap, text.overflow = True, "ellipsis"
        set_text(self, text)
