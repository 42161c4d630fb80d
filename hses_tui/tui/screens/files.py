"""Screen 5, Files: the controller's files with a pattern filter; download, upload, delete."""

from __future__ import annotations

from typing import Any

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal
from textual.widgets import DataTable, Input, Label, ProgressBar

from hses_tui.protocol import MAX_NAME

from ..widgets.steady_input import SteadyInput
from ..widgets.tables import set_text, sync_rows
from .base import Panel

DEFAULT_PATTERN = "*.JBI"


class Files(Panel):
    """File list (not polled: read on entry, on Enter in the filter and with r)."""

    SCREEN_ID = "files"
    TITLE = "Files"
    POLLED = False
    BINDINGS = [
        ("r", "reload", "Reload"),
        ("d", "download", "Download"),
        ("u", "upload", "Upload"),
        ("x", "delete", "Delete"),
        Binding("slash", "filter", "Filter", show=False),
    ]

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.pattern = DEFAULT_PATTERN
        self.names: list[str] = []
        self.loaded = False

    def compose(self) -> ComposeResult:
        with Horizontal(classes="bar"):
            yield Label("Pattern", classes="heading")
            yield SteadyInput(value=DEFAULT_PATTERN, id="pattern", max_length=32, compact=True)
            yield Label("", id="files-info")
        table = DataTable(id="file-table", cursor_type="row")
        # As wide as the longest name a controller may have: an auto-width column starts at the
        # header's 4 cells, and Textual 8.2.8 can keep the first row rendered at that width
        # ("MAST" for MASTER.JBI) after the column grows.
        table.add_column("Name", key="name", width=MAX_NAME)
        yield table
        with Horizontal(id="transfer", classes="bar"):
            yield Label("", id="transfer-label")
            yield ProgressBar(id="transfer-bar", show_eta=False)

    def on_mount(self) -> None:
        set_text(self.query_one("#transfer-label", Label), Text(f"Downloads go to {self.hses.download_dir}"))
        self.query_one("#transfer-bar", ProgressBar).display = False

    def focus_main(self) -> None:
        self.query_one("#file-table", DataTable).focus()

    def activated(self) -> None:
        if not self.loaded:
            self.action_reload()

    def action_filter(self) -> None:
        self.query_one("#pattern", Input).focus()

    def on_input_submitted(self, event: Input.Submitted) -> None:
        if event.input.id == "pattern":
            self.pattern = event.value.strip() or DEFAULT_PATTERN
            self.action_reload()
            self.focus_main()

    def action_reload(self) -> None:
        self.hses.list_files(self.pattern)

    def show_names(self, names: list[str], pattern: str) -> None:
        self.loaded = True
        self.names = list(names)
        rows = [(f"f{i}:{n}", (Text(n),)) for i, n in enumerate(self.names)]
        sync_rows(self.query_one("#file-table", DataTable), rows)
        set_text(self.query_one("#files-info", Label), Text(f"{len(self.names)} file(s) matching {pattern}"))

    def show_problem(self, text: str) -> None:
        set_text(self.query_one("#files-info", Label), Text(text))

    def selected(self) -> str | None:
        table = self.query_one("#file-table", DataTable)
        if not table.row_count or not self.names:
            return None
        row = table.cursor_row
        return self.names[row] if 0 <= row < len(self.names) else None

    def action_download(self) -> None:
        name = self.selected()
        if name is None:
            self.app.notify("Select a file first.", severity="warning")
            return
        self.hses.download_file(name)

    def action_upload(self) -> None:
        self.hses.upload_file()

    def action_delete(self) -> None:
        name = self.selected()
        if name is None:
            self.app.notify("Select a file first.", severity="warning")
            return
        self.hses.delete_file(name)

    # ----------------------------------------------------------------- progress
    def transfer_started(self, label: str, total: int | None) -> None:
        self.query_one("#transfer-bar", ProgressBar).display = True
        set_text(self.query_one("#transfer-label", Label), Text(label))
        self.query_one("#transfer-bar", ProgressBar).update(total=total, progress=0)

    def transfer_progress(self, done: int, total: int | None) -> None:
        self.query_one("#transfer-bar", ProgressBar).update(total=total, progress=done)

    def transfer_finished(self, label: str) -> None:
        set_text(self.query_one("#transfer-label", Label), Text(label))
