"""Many controllers in one process: a Fleet of ControllerSessions and the overview's lines.

No Textual, no Rich (tests/test_import_hygiene.py): the app's fleet view (tui/fleet.py) shows it.
"""

from .fleet import Fleet, Member
from .overview import (ALARM, COLUMNS, FINE, FLEET_JOB, HELD, LATE, OFFLINE, OverviewRow, armed_words, in_order, matches,
                       row_of, summary)

__all__ = ["Fleet", "Member", "COLUMNS", "OverviewRow", "FLEET_JOB", "row_of", "in_order", "matches", "summary",
           "armed_words", "ALARM", "OFFLINE", "LATE", "HELD", "FINE"]
