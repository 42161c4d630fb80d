"""``hses-tui --host H --record FILE`` (or ``record = "FILE"`` in a profile): the app records
its own poll rounds (hses_tui/record/session_feed.py); a file problem stops the recording, says
so on the status bar and in the log, and the monitor goes on."""

from __future__ import annotations

import time
from typing import Any

from hses_tui.record import Recorder, RecordingError, RecordingWriter, labels, parse_targets
from hses_tui.record.session_feed import SessionRecorder


def start_recording(app: Any) -> SessionRecorder | None:
    """Attach a recorder to ``app.session`` (connected) when the settings ask for one."""
    settings = app.settings
    target = str(getattr(settings, "record", "") or "")
    if not target:
        return None
    path = time.strftime(target)  # cell3-%Y%m%d-%H%M.hsesrec: a new file per start
    try:
        targets = parse_targets(list(getattr(settings, "watch", ()) or ()))
        writer = RecordingWriter(path, {
            "controller": app.controller_name, "host": settings.host, "port": settings.robot_port,
            "interval": float(settings.interval), "group": "R1", "encoding": settings.encoding,
            "started": time.time(), "snapshot_s": 10.0, "watch": [{"address": a} for a in labels(targets)]})
    except (RecordingError, ValueError) as exc:
        text = f"not recording: {exc}"
        app.bar.change(problem=text)
        app.log_event("app", text)
        return None

    def stopped(text: str) -> None:
        app.bar.change(problem=text)
        app.log_event("app", text)

    app.log_event("app", f"recording every round into {path}")
    return SessionRecorder(app.session, Recorder(writer), targets, "R1", on_error=stopped)


__all__ = ["start_recording"]
