"""Small modal dialogs: confirm (focus on Cancel), typed confirm, text prompt."""

from __future__ import annotations

from typing import Callable

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import ModalScreen
from ..widgets.safe_text import safe
from ..widgets.steady_input import SteadyInput
from textual.widgets import Button, Input, Label, Static


class Confirm(ModalScreen[bool]):
    """Yes / no. Cancel has the focus, so a stray Enter does nothing dangerous."""

    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, title: str, body: Text | str, confirm: str = "Confirm") -> None:
        super().__init__()
        self.title_text = title
        self.body = safe(body)  # may quote controller text
        self.confirm_label = confirm

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog"):
            yield Label(Text(self.title_text, style="bold"))
            yield Static(self.body, id="body")
            with Horizontal(classes="buttons"):
                yield Button("Cancel", id="cancel")
                yield Button(self.confirm_label, id="ok", variant="warning")

    def on_mount(self) -> None:
        self.query_one("#cancel", Button).focus()

    def on_button_pressed(self, event: Button.Pressed) -> None:
        self.dismiss(event.button.id == "ok")

    def action_cancel(self) -> None:
        self.dismiss(False)


class TypedConfirm(ModalScreen[bool]):
    """Confirms only when the operator types ``word`` exactly (delete, overwrite)."""

    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, title: str, body: Text | str, word: str, confirm: str = "Confirm") -> None:
        super().__init__()
        self.title_text = title
        self.body = safe(body)  # may quote controller text
        self.word = word
        self.confirm_label = confirm

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog"):
            yield Label(Text(self.title_text, style="bold"))
            yield Static(self.body)
            yield Label(Text(f"Type {self.word} to confirm:"))
            yield SteadyInput(id="typed")
            yield Label("", id="problem", classes="problem")
            with Horizontal(classes="buttons"):
                yield Button("Cancel", id="cancel")
                yield Button(self.confirm_label, id="ok", variant="error")

    def on_mount(self) -> None:
        self.query_one("#typed", Input).focus()

    def _check(self) -> None:
        if self.query_one("#typed", Input).value == self.word:
            self.dismiss(True)
        else:
            self.query_one("#problem", Label).update(Text(f"That is not {self.word}; nothing done."))

    def on_input_submitted(self, event: Input.Submitted) -> None:
        self._check()

    def on_button_pressed(self, event: Button.Pressed) -> None:
        if event.button.id == "ok":
            self._check()
        else:
            self.dismiss(False)

    def action_cancel(self) -> None:
        self.dismiss(False)


class Prompt(ModalScreen["str | None"]):
    """Asks for one line of text; ``check`` returns a problem (refused in place) or ""."""

    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, title: str, label: str, value: str = "",
                 check: Callable[[str], str] | None = None, placeholder: str = "") -> None:
        super().__init__()
        self.title_text = title
        self.label = label
        self.value = value
        self.check = check or (lambda _text: "")
        self.placeholder = placeholder

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog"):
            yield Label(Text(self.title_text, style="bold"))
            yield Label(Text(self.label))
            yield SteadyInput(value=self.value, id="text", placeholder=self.placeholder)
            yield Label("", id="problem", classes="problem")
            with Horizontal(classes="buttons"):
                yield Button("Cancel", id="cancel")
                yield Button("OK", id="ok", variant="primary")

    def on_mount(self) -> None:
        self.query_one("#text", Input).focus()

    def _submit(self) -> None:
        text = self.query_one("#text", Input).value
        problem = self.check(text)
        if problem:
            self.query_one("#problem", Label).update(Text(problem))
        else:
            self.dismiss(text)

    def on_input_submitted(self, event: Input.Submitted) -> None:
        self._submit()

    def on_button_pressed(self, event: Button.Pressed) -> None:
        if event.button.id == "ok":
            self._submit()
        else:
            self.dismiss(None)

    def action_cancel(self) -> None:
        self.dismiss(None)
