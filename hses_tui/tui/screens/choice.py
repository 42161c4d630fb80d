"""Pick one of a list (a job from the controller's list, a cycle mode, a poll interval): nothing
to type wrong. A filter field narrows a long list by substring (``WELD`` finds WELD-A01)."""

from __future__ import annotations

from typing import Any, Sequence

from rich.text import Text
from textual.app import ComposeResult
from textual.containers import Vertical
from textual.widgets import Input, Label, OptionList
from textual.widgets.option_list import Option

from ..widgets.safe_text import one_line
from ..widgets.steady_input import SteadyInput
from .dialogs import Dialog


class Choice(Dialog["Any | None"]):
    """``choices``: (label, value) in the order shown; ``current``: the value marked "(now)".
    Enter picks the highlighted one; Esc picks none."""

    def __init__(self, title: str, prompt: str, choices: Sequence[tuple[str, Any]], *,
                 current: Any = None, filter: bool = False) -> None:
        super().__init__()
        self.title_text = title
        self.prompt = prompt
        self.choices = list(choices)
        self.current = current
        self.with_filter = filter
        self.shown: list[tuple[str, Any]] = list(self.choices)

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog", id="choice"):
            yield Label(Text(self.title_text, style="bold"))
            yield Label(Text(self.prompt))
            if self.with_filter:
                yield SteadyInput(placeholder="filter: part of a name", id="choice-filter", compact=True)
            yield OptionList(id="choices")
            yield Label("", id="problem", classes="problem")
            yield from self.buttons()

    def on_mount(self) -> None:
        self._fill("")
        self.query_one("#choices", OptionList).focus()

    def _fill(self, needle: str) -> None:
        needle = needle.strip().casefold()
        self.shown = [c for c in self.choices if needle in c[0].casefold()]
        options = self.query_one("#choices", OptionList)
        options.clear_options()
        for n, (label, value) in enumerate(self.shown):
            text = one_line(label)  # job names are controller text
            if value == self.current:
                text.append("  (now)", style="dim")
            options.add_option(Option(text, id=f"c{n}"))
        if self.shown:
            now = next((n for n, c in enumerate(self.shown) if c[1] == self.current), 0)
            options.highlighted = now
        self.problem("" if self.shown else f"Nothing matches {needle!r}." if needle else "The list is empty.")

    def on_input_changed(self, event: Input.Changed) -> None:
        if event.input.id == "choice-filter":
            self._fill(event.value)

    def on_input_submitted(self, event: Input.Submitted) -> None:
        """Enter in the filter: the only match is the pick; else on to the list (not Dialog's OK:
        Textual would run its handler too, after this one)."""
        event.stop()
        event.prevent_default()
        if len(self.shown) == 1:
            self.dismiss(self.shown[0][1])
        else:
            self.query_one("#choices", OptionList).focus()

    def submit(self) -> None:
        index = self.query_one("#choices", OptionList).highlighted
        if index is None or not 0 <= index < len(self.shown):
            self.problem("Pick one of the list first.")
            return
        self.dismiss(self.shown[index][1])

    def on_option_list_option_selected(self, event: OptionList.OptionSelected) -> None:
        event.stop()
        self.submit()
