"""The alarm history merged across its five classes, newest first, and as CSV (issue 11 §1).

0x71 reads each class separately, newest first within it (PROTOCOL.md §5.2); the merge orders by
the alarm's own time (``YYYY/MM/DD HH:MM``, §4.1). An entry whose time cannot be read keeps its
place within its class, after the dated ones.
"""

from __future__ import annotations

import calendar
import csv
import io
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Iterable, Mapping, Sequence

from hses_tui.protocol import Alarm, AlarmCategory

if TYPE_CHECKING:
    from hses_tui.client import HSESClient

#: The classes as the pendant names them.
PENDANT_NAMES = {AlarmCategory.MAJOR: "major", AlarmCategory.MINOR: "minor",
                 AlarmCategory.USER_SYSTEM: "user (system)", AlarmCategory.USER: "user (user)",
                 AlarmCategory.OFFLINE: "off-line"}
CSV_COLUMNS = ("time", "code", "sub_code", "name", "category")


@dataclass(frozen=True)
class HistoryEntry:
    alarm: Alarm
    category: AlarmCategory
    position: int  # 1 = the newest of its class (the 0x71 instance offset)

    @property
    def category_name(self) -> str:
        return PENDANT_NAMES[self.category]


def _time_key(alarm: Alarm) -> float | None:
    try:
        return calendar.timegm(time.strptime(alarm.time.text.strip(), "%Y/%m/%d %H:%M"))
    except (ValueError, OverflowError):
        return None


def merge_history(by_category: Mapping[AlarmCategory, Sequence[Alarm]]) -> list[HistoryEntry]:
    """Every class's entries in one list, newest first (ties: major before minor, and so on)."""
    entries = [HistoryEntry(alarm, category, n)
               for category in sorted(by_category) for n, alarm in enumerate(by_category[category], 1)]

    def key(entry: HistoryEntry) -> tuple[int, float]:
        stamp = _time_key(entry.alarm)
        return (1, 0.0) if stamp is None else (0, -stamp)
    return sorted(entries, key=key)  # stable: undated entries keep their class order


async def read_merged_history(client: "HSESClient", categories: Iterable[AlarmCategory],
                              count: int = 10) -> list[HistoryEntry]:
    """Up to ``count`` newest entries of each class (reads only), merged."""
    return merge_history({c: await client.read_alarm_history(c, count) for c in categories})


_FORMULA_START = ("=", "+", "-", "@", "\t", "\r")


def _cell(text: str) -> str:
    # Controller text opened in a spreadsheet must not run as a formula (OWASP CSV injection).
    return "'" + text if text.startswith(_FORMULA_START) else text


def history_csv(entries: Iterable[HistoryEntry], clean=lambda text: text) -> str:
    """RFC 4180 CSV with a header row; ``clean`` makes controller text harmless for the output
    (the CLI passes its control-character escaping)."""
    out = io.StringIO()
    writer = csv.writer(out)
    writer.writerow(CSV_COLUMNS)
    for e in entries:
        writer.writerow([_cell(clean(e.alarm.time.text)), e.alarm.code, e.alarm.data,
                         _cell(clean(e.alarm.name.text)), e.category_name])
    return out.getvalue()
