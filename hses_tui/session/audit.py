"""The audit trail: every write and control command as one JSON line in the log folder.

Fields: time, controller, target, old, new, result. One line per attempt, appended and flushed at
once, so a crash or a lost terminal loses nothing already done.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hses_tui.jsonsafe import dumps

from .clock import Clock

AUDIT_FILE = "audit.jsonl"


@dataclass(frozen=True)
class AuditRecord:
    """One write or control command and how it ended."""

    time: str
    controller: str
    target: str
    old: Any
    new: Any
    result: str


class AuditTrail:
    """Appends records to ``<log_dir>/audit.jsonl``; keeps going (and says so) if the folder is unwritable."""

    def __init__(self, log_dir: Path | None, controller: str, clock: Clock) -> None:
        # No folder (a replay, an exporter): records are made and returned, nothing is written.
        self.path = Path(log_dir) / AUDIT_FILE if log_dir is not None else None
        self.controller = controller
        self.clock = clock
        self.problem: str = ""

    def record(self, target: str, old: Any, new: Any, result: str) -> AuditRecord:
        entry = AuditRecord(
            time=self.clock.now().isoformat(timespec="seconds"),
            controller=self.controller,
            target=target,
            old=_plain(old),
            new=_plain(new),
            result=result,
        )
        if self.path is None:
            return entry
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            with self.path.open("a", encoding="utf-8") as out:
                # Strict JSON: a NaN read from the controller is a flagged null (hses_tui/jsonsafe.py).
                out.write(dumps(entry.__dict__) + "\n")
            self.problem = ""
        except OSError as error:
            self.problem = f"audit file {self.path} cannot be written: {error.strerror or error}"
        return entry


def _plain(value: Any) -> Any:
    """JSON-friendly form of a controller value (Text, Position, ...)."""
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return str(value)
