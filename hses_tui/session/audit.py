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
    if hasattr(value, "axes") and hasattr(value, "frame") and callable(getattr(value, "values", None)):
        return _position(value)
    return str(value)


def _position(value: Any) -> dict[str, Any]:
    """A P / BP / EX value as the pendant shows it (mm and degrees, or pulses) beside the raw
    integers that were sent (PROTOCOL.md §4.2: µm and 0.0001 degrees in a cartesian frame)."""
    frame = value.frame
    unit = getattr(value, "unit", None)
    if unit is not None:
        units = [unit(axis) for axis in range(len(value.axes))]
    else:  # BP / EX: no per-axis unit; a cartesian base axis is mm (§4.2)
        units = ["mm" if getattr(frame, "cartesian", False) else "pulse"] * len(value.axes)
    out: dict[str, Any] = {"frame": getattr(frame, "name", str(frame)),
                           "values": [_shown(v, u) for v, u in zip(value.values(), units)],
                           "raw": [int(a) for a in value.axes]}
    for key in ("figure", "tool", "user_frame"):
        if hasattr(value, key):
            out[key] = int(getattr(value, key))
    return out


def _shown(value: float, unit: str) -> str:
    """As exact as the controller keeps it: µm (3 decimals of mm), 0.0001 degrees, whole pulses."""
    if unit == "mm":
        return f"{value:.3f} mm"
    if unit == "deg":
        return f"{value:.4f} deg"
    return f"{int(value)} {unit}".strip()
