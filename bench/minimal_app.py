"""The start-up baseline of benchmark 7: the smallest Textual app that shows one line of text."""

from textual.app import App, ComposeResult
from textual.widgets import Static


class Minimal(App):
    def compose(self) -> ComposeResult:
        yield Static("SERVO ON")


if __name__ == "__main__":
    Minimal().run()
