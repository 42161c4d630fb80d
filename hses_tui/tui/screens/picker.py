"""Local file picker for uploads: a directory tree, or a path typed in. A folder typed in (``/``,
``~/jobs``, ``..``) becomes the tree's folder, so any folder can be reached (issue 11 item 7)."""

from __future__ import annotations

from pathlib import Path
from typing import Iterable

from rich.text import Text
from textual.app import ComposeResult
from textual.containers import Vertical
from ..widgets.steady_input import SteadyInput
from textual.widgets import DirectoryTree, Input, Label

from .dialogs import Dialog


class LocalTree(DirectoryTree):
    """Hides dot files: a pendant folder is jobs and data, not configuration."""

    def filter_paths(self, paths: Iterable[Path]) -> Iterable[Path]:
        return [p for p in paths if not p.name.startswith(".")]


class FilePicker(Dialog["Path | None"]):
    """Pick a local file to upload."""

    def __init__(self, start: Path) -> None:
        super().__init__()
        self.start = start
        self.folder = start  # the tree's folder: where a relative path is looked for

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog", id="picker"):
            yield Label(Text("Upload: choose a local file", style="bold"))
            yield SteadyInput(placeholder="type a file or folder path and press Enter (Tab: the tree)",
                              id="path")
            yield LocalTree(self.start, id="tree")
            yield Label("", id="problem", classes="problem")
            yield from self.buttons("Choose")

    def on_mount(self) -> None:
        # A path can be typed at once (the tryout: the keys went to the tree); Tab reaches the tree.
        self.query_one("#path", Input).focus()

    def on_directory_tree_file_selected(self, event: DirectoryTree.FileSelected) -> None:
        self.query_one("#path", Input).value = str(event.path)

    def submit(self) -> None:
        text = self.query_one("#path", Input).value.strip()
        if not text:
            self.problem("Select a file in the tree or type its path.")
            return
        path = Path(text).expanduser()
        if not path.is_absolute():
            path = self.folder / path
        if path.is_dir():
            self.folder = path.resolve()
            self.query_one("#tree", LocalTree).path = self.folder
            self.query_one("#path", Input).value = ""
            self.problem(f"Showing {self.folder}: choose a file in it.")
            return
        if not path.is_file():
            self.problem(f"{path} is not a file.")
            return
        self.dismiss(path)
