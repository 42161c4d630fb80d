"""Pick one of a list (a job from the controller's list, a cycle mode, a poll interval): nothing
to type wrong. A filter field narrows a long list by substring (``WELD`` finds WELD-A01)."""

from __future__ import annotations

from typing import Any, Sequence

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import ModalScreen
from textual.widgets import Button, Input, Label, OptionList
from textual.widgets.option_list import Option

from ..widgets.safe_text import one_line
from ..widgets.steady_input import SteadyInput


class Choice(ModalScreen["Any | None"]):
    """``choices``: (label, value) in the order shown; ``current``: the value marked "(now)".
    Enter picks the highlighted one; Esc picks none."""

    BINDINGS = [Binding("escape", "cancel", "Cancel")]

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
            with Horizontal(classes="buttons"):
                yield Button("Cancel", id="cancel")
                yield Button("OK", id="ok", variant="primary")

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
        problem = "" if self.shown else f"Nothing matches {needle!r}." if needle else "The list is empty."
        self.query_one("#problem", Label).update(Text(problem))

    def on_input_changed(self, event: Input.Changed) -> None:
        if event.input.id == "choice-filter":
            self._fill(event.value)

    def on_input_submitted(self, event: Input.Submitted) -> None:
        event.stop()
        if len(self.shown) == 1:
            self.dismiss(self.shown[0][1])
        else:
            self.query_one("#choices", OptionList).focus()

    def _pick(self) -> None:
        index = self.query_one("#choices", OptionList).highlighted
        if index is None or not 0 <= index < len(self.shown):
            self.query_one("#problem", Label).update(Text("Pick one of the list first."))
            return
        self.dismiss(self.shown[index][1])

    def on_option_list_option_selected(self, event: OptionList.OptionSelected) -> None:
        event.stop()
        self._pick()

    def on_button_pressed(self, event: Button.Pressed) -> None:
        if event.button.id == "ok":
            self._pick()
        else:
            self.dismiss(None)

    def action_cancel(self) -> None:
        self.dismiss(None)
