"""Small modal dialogs: confirm (focus on Cancel), typed confirm, text prompt; and ``Dialog``, the
part every dialog shares (the editor, the choice list and the file picker too): Cancel and OK
buttons, Esc as Cancel, Enter in a field as OK, a line that says what is wrong."""

from __future__ import annotations

from typing import Any, Callable, TypeVar

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import ModalScreen
from ..widgets.safe_text import safe
from ..widgets.steady_input import SteadyInput
from textual.widgets import Button, Input, Label, Static

Result = TypeVar("Result")


class Dialog(ModalScreen[Result]):
    """Esc and Cancel dismiss with ``CANCELLED``; OK and Enter in a field call ``submit``, which
    dismisses with the answer or says in ``#problem`` what is wrong (the dialog stays)."""

    BINDINGS = [Binding("escape", "cancel", "Cancel")]
    CANCELLED: Any = None

    @staticmethod
    def buttons(ok: str = "OK", variant: str = "primary") -> ComposeResult:
        with Horizontal(classes="buttons"):
            yield Button("Cancel", id="cancel")
            yield Button(ok, id="ok", variant=variant)  # type: ignore[arg-type]

    def submit(self) -> None:
        raise NotImplementedError

    def problem(self, text: str) -> None:
        self.query_one("#problem", Label).update(Text(text))

    def on_input_submitted(self, event: Input.Submitted) -> None:
        event.stop()
        self.submit()

    def on_button_pressed(self, event: Button.Pressed) -> None:
        if event.button.id == "ok":
            self.submit()
        else:
            self.action_cancel()

    def action_cancel(self) -> None:
        self.dismiss(self.CANCELLED)


class Confirm(Dialog[bool]):
    """Yes / no. Cancel has the focus, so a stray Enter does nothing dangerous."""

    CANCELLED = False

    def __init__(self, title: str, body: Text | str, confirm: str = "Confirm") -> None:
        super().__init__()
        self.title_text = title
        self.body = safe(body)  # may quote controller text
        self.confirm_label = confirm

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog"):
            yield Label(Text(self.title_text, style="bold"))
            yield Static(self.body, id="body")
            yield from self.buttons(self.confirm_label, "warning")

    def on_mount(self) -> None:
        self.query_one("#cancel", Button).focus()

    def submit(self) -> None:
        self.dismiss(True)


class TypedConfirm(Dialog[bool]):
    """Confirms only when the operator types ``word`` exactly (delete, overwrite)."""

    CANCELLED = False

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
            yield from self.buttons(self.confirm_label, "error")

    def on_mount(self) -> None:
        self.query_one("#typed", Input).focus()

    def submit(self) -> None:
        if self.query_one("#typed", Input).value == self.word:
            self.dismiss(True)
        else:
            self.problem(f"That is not {self.word}; nothing done.")


class Prompt(Dialog["str | None"]):
    """Asks for one line of text; ``check`` returns a problem (refused in place) or ""."""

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
            yield from self.buttons()

    def on_mount(self) -> None:
        self.query_one("#text", Input).focus()

    def submit(self) -> None:
        text = self.query_one("#text", Input).value
        problem = self.check(text)
        if problem:
            self.problem(problem)
        else:
            self.dismiss(text)
