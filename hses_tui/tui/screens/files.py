"""Screen 5, Files: the controller's files with a filter; download, upload, delete; a job's preview.

The filter takes a list pattern (``*.DAT``: the controller matches only ``*.EXT``, PROTOCOL.md
§9.4), a glob (``WELD*.JBI``) or plain text matched as a substring (``WELD`` finds WELD-A01.JBI),
both matched here on the controller's list. A selected job is downloaded (a read, on the file
port) and shown highlighted beside the list, with how it compares to the copy in the download
folder: same, older (its ``///DATE`` is earlier) or different.
"""

from __future__ import annotations

import fnmatch
import re
from pathlib import Path
from time import monotonic
from typing import Any

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.widgets import DataTable, Input, Label, ProgressBar

from hses_tui.client import TransferCancelled
from hses_tui.protocol import MAX_NAME, HSESError

from ..context import GIVE_WAY
from ..widgets.file_preview import FilePreview
from ..widgets.steady_input import SteadyInput
from ..widgets.tables import set_text, sync_rows
from .base import Panel

DEFAULT_PATTERN = "*.JBI"
_LIST_PATTERN = re.compile(r"^\*\.[A-Za-z0-9]{1,3}$")
#: Jobs larger than this are not previewed (a preview is a whole download).
PREVIEW_LIMIT = 512 * 1024
PROGRESS_EVERY = 0.05  # seconds between two moves of the transfer bar


def list_and_filter(text: str, current: str = DEFAULT_PATTERN) -> tuple[str, str]:
    """(pattern for the controller's list, filter applied here) for what the operator typed."""
    text = text.strip()
    if not text:
        return DEFAULT_PATTERN, ""
    if _LIST_PATTERN.match(text):
        return text.upper(), ""
    extension = re.search(r"\.([A-Za-z0-9]{1,3})$", text)
    pattern = f"*.{extension.group(1).upper()}" if extension and "*" not in extension.group(1) else current
    return pattern, text


def matches(name: str, wanted: str) -> bool:
    if not wanted:
        return True
    if any(c in wanted for c in "*?["):
        return fnmatch.fnmatchcase(name.upper(), wanted.upper())
    return wanted.casefold() in name.casefold()


def _date(data: bytes) -> str:
    """A job's ``///DATE`` (``2024/05/14 08:30``: sortable as text), "" when it has none."""
    found = re.search(rb"^///DATE\s+([0-9/: ]+)", data, re.MULTILINE)
    return found.group(1).decode("ascii").strip() if found else ""


def compare_local(local: Path, data: bytes) -> str:
    """How the copy in the download folder compares to the controller's file, in words."""
    try:
        mine = local.read_bytes()
    except FileNotFoundError:
        return "no local copy in the download folder"
    except OSError as error:
        return f"the local copy cannot be read: {error.strerror or error}"
    if mine == data:
        return "local copy: the same"
    ours, theirs = _date(mine), _date(data)
    if ours and theirs and ours < theirs:
        return f"local copy: older ({ours}; the controller's is {theirs})"
    return "local copy: different" + (f" (dated {ours}; the controller's {theirs})" if ours or theirs else "")


class Files(Panel):
    """File list (not polled: read on entry, on Enter in the filter and with r)."""

    SCREEN_ID = "files"
    TITLE = "Files"
    POLLED = False
    # The preview's line wraps in its pane (as wide as its text, it ran off the screen).
    DEFAULT_CSS = "Files #preview-info { width: 1fr; }"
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
        self.wanted = ""  # the filter applied here (substring or glob)
        self.names: list[str] = []
        self.all_names: list[str] = []  # the controller's list for the pattern, before the filter
        self.loaded = False
        self.previewed = ""
        self._bar_drawn = 0.0  # when the transfer bar last moved (monotonic)

    def compose(self) -> ComposeResult:
        with Horizontal(classes="bar", id="files-bar"):
            yield Label("Pattern", classes="heading")
            yield SteadyInput(value=DEFAULT_PATTERN, id="pattern", max_length=32, compact=True,
                              placeholder="*.JBI, WELD or WELD*.JBI")
            yield Label("", id="files-info")
        with Horizontal(id="files-main"):
            table = DataTable(id="file-table", cursor_type="row")
            # As wide as the longest name a controller may have: an auto-width column starts at the
            # header's 4 cells, and Textual 8.2.8 can keep the first row rendered at that width
            # ("MAST" for MASTER.JBI) after the column grows.
            table.add_column("Name", key="name", width=MAX_NAME)
            yield table
            with Vertical(id="preview-box"):
                yield Label("", id="preview-info")
                yield FilePreview(id="preview")  # Tab into it to scroll the whole job
        with Horizontal(id="transfer", classes="bar"):
            yield Label("", id="transfer-label")
            yield ProgressBar(id="transfer-bar", show_eta=False)

    def on_mount(self) -> None:
        self._transfer_line(f"Downloads go to {self.hses.download_dir}")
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
            pattern, self.wanted = list_and_filter(event.value, self.pattern)
            if pattern != self.pattern or not self.loaded:
                self.pattern = pattern
                self.action_reload()
            else:
                self.show_names(self.all_names, pattern)  # the same list, filtered again
            self.focus_main()

    def action_reload(self) -> None:
        self.hses.list_files(self.pattern)

    def show_names(self, names: list[str], pattern: str) -> None:
        kept = self.selected()
        self.loaded = True
        self.all_names = list(names)
        self.names = [n for n in self.all_names if matches(n, self.wanted)]
        rows = [(f"f{i}:{n}", (Text(n),)) for i, n in enumerate(self.names)]
        table = self.query_one("#file-table", DataTable)
        sync_rows(table, rows)
        if kept in self.names:
            # The highlighted file stays highlighted in the new list (kept by its row's index, the
            # file listed before it gone: the next one, previewed, and d downloaded that one).
            table.move_cursor(row=self.names.index(kept), animate=False)
        if not self.wanted:
            info = f"{len(self.names)} file(s) matching {pattern}"
        elif self.names:
            info = f"{len(self.names)} of {len(self.all_names)} {pattern} file(s) match {self.wanted}"
        else:
            info = f"nothing matches {self.wanted}"  # the whole sentence where there is room: below
        set_text(self.query_one("#files-info", Label), Text(info, no_wrap=True, overflow="ellipsis"))
        if not self.names:
            self.previewed = ""
            self._preview_text(self._nothing_words(pattern))

    def _nothing_words(self, pattern: str) -> str:
        """What an empty list means, and what to do (in the preview's place: an 80-column bar
        has no room for it)."""
        if not self.all_names:
            return f"The controller has no {pattern} file. r reads the list again."
        return (f"Nothing matches {self.wanted}: the controller has {len(self.all_names)} {pattern} "
                "file(s). / changes the filter; an empty filter lists them all.")

    # ----------------------------------------------------------------- preview
    def on_data_table_row_highlighted(self, event: DataTable.RowHighlighted) -> None:
        if event.data_table.id != "file-table":
            return
        name = self.selected()
        if name and name != self.previewed:
            self.previewed = name
            if name.upper().endswith(".JBI"):
                self._preview_text(f"{name}: reading ...")
                self.run_worker(self._preview(name), group="preview", exclusive=True, exit_on_error=False)
            else:
                self._preview_text(f"{name}: only jobs (.JBI) are previewed")

    async def _preview(self, name: str) -> None:
        client = self.hses.client
        if client is None:
            return
        # Refused only beside the operator's own file work: the app's own reads (name files, the
        # running job) give way to a preview (context.operators below).
        if self.hses.context.operator_work or self.hses.session.slots.held("file"):
            self._preview_text(f"{name}: no preview while a transfer runs (select it again after)")
            self.previewed = ""
            return
        try:
            async with self.hses.context.operators(f"preview {name}", passing=True):  # before the name files
                data = await client.read_file(name)
        except TransferCancelled as error:
            # It gave way to the operator's own file work (context.give_way's reason), or the
            # operator's Esc ended it (cancel_operator_work): nothing failed either way.
            if GIVE_WAY in str(error):
                words = "preview stopped for your file work (select it again after)"
            else:
                words = "preview cancelled (select it again to preview it)"
            self._preview_text(f"{name}: {words}")
            self.previewed = ""
            return
        except HSESError as error:
            from ..words import explain
            self._preview_text(f"{name}: no preview: {explain(error)}")
            self.previewed = ""
            return
        if name != self.previewed:
            return
        self._preview_data = (name, data)
        encoding = getattr(getattr(client, "config", None), "encoding", "cp932")
        self._preview_text(self._preview_info(name, data))
        self.query_one("#preview", FilePreview).show(data, encoding, PREVIEW_LIMIT)

    _preview_data: tuple[str, bytes] = ("", b"")  # the job previewed: its name and content

    def _preview_info(self, name: str, data: bytes) -> str:
        return f"{name}  {len(data)} bytes\n{compare_local(self.hses.download_dir / name, data)}"

    def local_copy_changed(self, name: str) -> None:
        """``name`` was just downloaded: the preview's comparison is said again (it kept saying
        "no local copy" beside the copy just made)."""
        shown, data = self._preview_data
        if name == self.previewed == shown:
            set_text(self.query_one("#preview-info", Label), Text(self._preview_info(name, data), style="bold"))

    def _preview_text(self, info: str) -> None:
        """The preview's info line; its body emptied (a job read shows it after)."""
        set_text(self.query_one("#preview-info", Label), Text(info, style="bold"))
        self.query_one("#preview", FilePreview).clear()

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
    def _transfer_line(self, text: str) -> None:
        # One line: a long path ends in "…" rather than wrapping out of sight.
        set_text(self.query_one("#transfer-label", Label), Text(text, no_wrap=True, overflow="ellipsis"))

    def transfer_started(self, label: str, total: int | None) -> None:
        self.query_one("#transfer-bar", ProgressBar).display = True
        self._transfer_line(label)
        self.query_one("#transfer-bar", ProgressBar).update(total=total, progress=0)
        self._bar_drawn = 0.0

    def transfer_progress(self, done: int, total: int | None) -> None:
        # Called for every block (a 1 MiB file: ~420): the bar moves at most 20 times a second,
        # and on the last block, so the transfer does not wait on the screen (issue 14).
        now = monotonic()
        if now - self._bar_drawn < PROGRESS_EVERY and (total is None or done < total):
            return
        self._bar_drawn = now
        self.query_one("#transfer-bar", ProgressBar).update(total=total, progress=done)

    def transfer_finished(self, label: str) -> None:
        # The bar goes: a cancelled transfer's 7 % beside "cancelled" read as still going.
        self.query_one("#transfer-bar", ProgressBar).display = False
        self._transfer_line(label)
