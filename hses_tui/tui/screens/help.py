"""The keys, in one modal (? or F1)."""

from __future__ import annotations

from rich.table import Table
from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Static

GLOBAL_KEYS = (
    ("1-7", "go to Dashboard, Alarms, I/O, Variables, Files, System, Log"),
    ("space", "pause / resume polling"),
    ("+ / -", "poll faster / slower"),
    ("ctrl+p", "commands by name: screens, poll interval, names, arming writes or control, files, "
               "alarm reset, hold, servo, job, theme, screenshot"),
    ("Esc", "cancel your file list or transfer under way"),  # one line at 80 columns
    ("? / F1", "this help"),
    ("ctrl+q / q", "quit"),
)


class Help(ModalScreen[None]):
    """Global keys and the keys of the screen it was opened from."""

    BINDINGS = [Binding("escape,q,question_mark,f1", "close", "Close")]

    def __init__(self, screen_title: str, screen_keys: list[tuple[str, str]]) -> None:
        super().__init__()
        self.screen_title = screen_title
        self.screen_keys = screen_keys

    def compose(self) -> ComposeResult:
        table = Table(show_header=False, box=None, padding=(0, 2))
        table.add_column(style="bold", no_wrap=True)
        table.add_column()
        table.add_row(Text("Everywhere", style="bold underline"), "")
        for key, what in GLOBAL_KEYS:
            table.add_row(key, what)
        table.add_row("", "")
        table.add_row(Text(self.screen_title, style="bold underline"), "")
        for key, what in self.screen_keys or [("", "no keys of its own")]:
            table.add_row(key, what)
        table.add_row("", "")
        table.add_row("", Text("Writes and control commands are off unless armed (badge top right); "
                               "HOLD goes out at once, the others ask first; none is repeated automatically.",
                               style="dim"))
        with VerticalScroll(classes="dialog", id="help"):
            yield Static(table)

    def action_close(self) -> None:
        self.dismiss(None)
