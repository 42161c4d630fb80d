"""The per-controller session: client, poller, latest data with its ages, link, audit, actions.

No Textual, no Rich (tests/test_import_hygiene.py): the TUI, a replay, a fleet and an exporter
all build on it. See docs/ARCHITECTURE.md, "session".
"""

from .actions import KINDS, OperatorActions, Outcome, Slots, result_of
from .audit import AuditRecord, AuditTrail
from .clock import Clock, FixedClock
from .poller import ALARM_HISTORY, INTERVALS, Poller, Read
from .reading import Reading, stale_after
from .refusals import expected_refusal
from .session import PANELS, ControllerSession
from .updates import (AlarmsRead, Detected, Event, LinkChanged, PanelRead, Problem, ReadFailed, StatusRead,
                      Update)
from .words import explain, reason_of, sentence

__all__ = [
    "ControllerSession", "PANELS", "Reading", "stale_after", "Poller", "Read", "INTERVALS", "ALARM_HISTORY",
    "OperatorActions", "Outcome", "Slots", "KINDS", "result_of", "AuditTrail", "AuditRecord",
    "Clock", "FixedClock", "StatusRead", "AlarmsRead", "PanelRead", "ReadFailed", "LinkChanged",
    "Detected", "Problem", "Event", "Update", "explain", "reason_of", "sentence", "expected_refusal",
]
