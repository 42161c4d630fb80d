"""The Alarms screen's ``x``: the history shown, as CSV in the download folder (issue 11 §1).

The CSV is the CLI's (``hses-tui alarms --history --csv``: hses_tui/context/alarms.py, controller
text made visible, no formula cells). The file appears whole or not at all (a temporary file
renamed into place). No Textual here.
"""

from __future__ import annotations

import os
import re
from datetime import datetime
from pathlib import Path
from typing import Iterable

from hses_tui.client.files import create_beside
from hses_tui.context import HistoryEntry, history_csv
from hses_tui.protocol import shown


def file_name(controller: str, when: datetime) -> str:
    """``alarm-history-cell3-20261214-221500.csv``; the controller's name kept to safe characters."""
    name = re.sub(r"[^A-Za-z0-9._-]+", "_", controller).strip("._") or "controller"
    return f"alarm-history-{name}-{when:%Y%m%d-%H%M%S}.csv"


def export_history(entries: Iterable[HistoryEntry], folder: Path, controller: str, when: datetime) -> Path:
    """Write the CSV; OSError (with nothing left behind) when the folder cannot take it."""
    text = history_csv(entries, clean=lambda value: str(shown(value)))
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / file_name(controller, when)
    handle, temporary = create_beside(path)  # the user's umask, as any new file
    try:
        with os.fdopen(handle, "w", encoding="utf-8", newline="") as out:
            out.write(text)
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise
    return path
