"""Small modal dialogs: confirm (focus on Cancel), typed confirm, text prompt; and ``Dialog``, the
part every dialog shares (the editor, the choice list and the file picker too): Cancel and OK
buttons, Esc as Cancel, Enter in a field as OK, a line that says what is wrong, and (a
confirmation) the words said when it is cancelled: Enter on the focused Cancel must not look like
"nothing happened"."""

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
    #: Said (a toast and the Log) when the dialog is cancelled; "" says nothing (the caller does).
    cancel_words = ""
    #: The Log's source of that line: the kind of work cancelled ("control", "write", "file").
    cancel_kind = "app"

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
        words, self.cancel_words = self.cancel_words, ""  # said once (Esc pressed twice)
        if words:
            self.app.notify(words, title="Cancelled", markup=False, timeout=5)
            self.app.log_event(self.cancel_kind, words)  # type: ignore[attr-defined]
        self.dismiss(self.CANCELLED)


def cancelled_words(title: str, cancelled: str | None) -> str:
    """"Write B005: cancelled, nothing sent" from the title "Write B005?" (None: that default)."""
    return cancelled if cancelled is not None else f"{safe(title).plain.rstrip('?')}: cancelled, nothing sent"


class Confirm(Dialog[bool]):
    """Yes / no. Cancel has the focus, so a stray Enter does nothing dangerous; the hint line says
    which keys confirm, and a cancel is said (``cancelled``: the words, "" for none)."""

    CANCELLED = False
    DEFAULT_CSS = "Confirm #hint { margin-top: 1; }"

    def __init__(self, title: str, body: Text | str, confirm: str = "Confirm",
                 cancelled: str | None = None, kind: str = "app", kept: str = "nothing is sent") -> None:
        super().__init__()
        self.cancel_kind = kind
        self.title_text = title
        self.body = safe(body)  # may quote controller text
        self.confirm_label = confirm
        self.cancel_words = cancelled_words(title, cancelled)
        self.kept = kept  # what Cancel leaves as it is, said in the hint ("nothing is sent")

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog"):
            yield Label(Text(self.title_text, style="bold"))
            yield Static(self.body, id="body")
            yield Label(Text(f"Tab then Enter: {self.confirm_label}.  Enter on Cancel or Esc: {self.kept}.",
                             style="dim"), id="hint")
            yield from self.buttons(self.confirm_label, "warning")

    def on_mount(self) -> None:
        self.query_one("#cancel", Button).focus()

    def submit(self) -> None:
        self.dismiss(True)


class TypedConfirm(Dialog[bool]):
    """Confirms only when the operator types ``word`` exactly (delete, overwrite)."""

    CANCELLED = False

    def __init__(self, title: str, body: Text | str, word: str, confirm: str = "Confirm",
                 cancelled: str | None = None, kind: str = "app") -> None:
        super().__init__()
        self.cancel_kind = kind
        self.title_text = title
        self.body = safe(body)  # may quote controller text
        self.word = word
        self.confirm_label = confirm
        self.cancel_words = cancelled_words(title, cancelled)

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
