"""Which of the Dashboard's panels show at each terminal size (issue 11 §3, §6), mixed into the
Dashboard through screens/overview.py.

- From WIDE (118) columns the watch list and the job listing are beside the axes (class ``-wide``,
  app.tcss), the trends under them; from WIDEST (170) the trends take the width (``-widest``).
- Below that (80x24, 100x32) the status bar, the alarms' line, the job and the positions stay on
  screen, and the rows under the positions hold one of trends, watch list and job listing, like
  tabs: ``l`` shows the next, the panel line (widgets/panel_switch.py) names them and the shown
  one's keys (classes ``-narrow``, ``-lower-trends`` / ``-lower-watch`` / ``-lower-job``). The
  watch list is the one shown when it holds values, and after ``w``.
- Below 30 rows the alarms' banner is compact (widgets/alarm_banner.py): a line an alarm.
- e, d and shift+arrows act only on a watch list on screen: with another panel in its place they
  show it and change nothing; where even that does not fit, they say so.
"""

from __future__ import annotations

from typing import Any

from ..widgets.alarm_banner import AlarmBanner
from ..widgets.panel_switch import LOWER, PanelSwitch
from ..widgets.watch_list import WatchList

#: At least this many columns: the side column beside the axes; from WIDEST the trends under the
#: axes take the width left by a side column of 86 (at 200 columns they were 78 wide, the side
#: column 120 with little in it).
WIDE, WIDEST = 118, 170
#: At least this many rows: the trends two rows high; three from TALLER. Below SHORT (80x24) the
#: axes lose their blank line above, for one more row of the panel under them.
TALL, TALLER, SHORT = 40, 50, 30


class SizeLayout:
    """The Dashboard's classes by size, and the lower panel below WIDE columns."""

    _part: Any  # screens/overview.py: the Dashboard's banner, watch list, trends or panel line

    def on_resize(self) -> None:
        self._set_classes(self._size_classes())  # set at mount already (``_show_lower``) for this size
        banner = self._part(AlarmBanner)
        if banner.compact != (self.app.size.height < SHORT):  # type: ignore[attr-defined]
            banner.compact = not banner.compact
            self.show_alarms(list(self.hses.session.alarms))  # type: ignore[attr-defined]
        self._show_lower()

    # ------------------------------------------------------------------ below 118 columns
    #: The lower panel the operator chose with ``l`` (None: the watch list when it holds values).
    _lower: str | None = None

    def lower(self) -> str:
        """The panel shown under the positions below 118 columns: trends, watch or job."""
        if self._lower is None:
            return "watch" if self._part(WatchList).items else "trends"
        return self._lower

    def _narrow(self) -> bool:
        return self.app.size.width < WIDE  # type: ignore[attr-defined]

    def _set_classes(self, wanted: dict[str, bool]) -> None:
        """Each class on or off, in one restyle of the Dashboard's tree (one ``set_class`` a class
        restyled it each time: nine at the first resize, every app start)."""
        classes = set(self.classes)  # type: ignore[attr-defined]
        self.set_classes((classes | {n for n, on in wanted.items() if on})  # type: ignore[attr-defined]
                         - {n for n, on in wanted.items() if not on})  # restyled only when changed

    def _lower_classes(self) -> dict[str, bool]:
        current, narrow = self.lower(), self._narrow()
        return {f"-lower-{key}": narrow and key == current for key in LOWER}

    def _size_classes(self) -> dict[str, bool]:
        """The classes for the app's size and the lower panel: the app's size is known at mount,
        so the first resize finds them set (a second restyle of the Dashboard's tree at every
        start, 30 widgets, before: issue 14)."""
        width, height = self.app.size  # type: ignore[attr-defined]
        return {"-wide": width >= WIDE, "-narrow": width < WIDE, "-widest": width >= WIDEST,
                "-short": height < SHORT, "-tall": TALL <= height < TALLER, "-taller": height >= TALLER,
                **self._lower_classes()}

    def _show_lower(self) -> None:
        current, narrow = self.lower(), self._narrow()
        self._set_classes(self._size_classes())
        if narrow:
            self._part(PanelSwitch).show(current, len(self._part(WatchList).items))
        # A focused table that is hidden (narrowed, or another panel shown) would take the keys
        # with it: no Dashboard key would work any more.
        focused = getattr(self.app, "focused", None)  # type: ignore[attr-defined]
        if narrow and current != "watch" and focused is not None and focused.id == "watch-table":
            self.focus()  # type: ignore[attr-defined]

    def action_lower_next(self) -> None:
        if not self._narrow():
            self.app.notify("At this width the trends, the watch list and the job listing are all "  # type: ignore
                            "shown: l switches between them below 118 columns.", timeout=3)
            return
        self._lower = LOWER[(LOWER.index(self.lower()) + 1) % len(LOWER)]
        self._show_lower()
        self.focus_main()

    def focus_main(self) -> None:
        """The keyboard goes to the watch list (its cursor) where it is shown, the Dashboard's keys
        still work; to the Dashboard itself where another panel is shown in its place."""
        if not self._narrow() or self.lower() == "watch":
            self.query_one("#watch-table").focus()  # type: ignore[attr-defined]
        else:
            self.focus()  # type: ignore[attr-defined]

    def _watch_on_screen(self) -> bool:
        """The watch list's cursor row lies inside the Dashboard (the regions are not clipped)."""
        table = self.query_one("#watch-table")  # type: ignore[attr-defined]
        row = table.region.y + 1 + table.cursor_row - round(table.scroll_y)  # under its header
        return table.region.height > 0 and row < self.region.bottom  # type: ignore[attr-defined]

    def _watch_hidden(self, key: str) -> bool:
        """True (and says so) where e, d and shift+arrows would act on a row the operator cannot see;
        where another panel has its place, the watch list is shown, and the key does nothing yet."""
        if self._narrow() and self.lower() != "watch":
            was = "trends" if self.lower() == "trends" else "job listing"
            self._lower = "watch"
            self._show_lower()
            self.focus_main()
            self.app.notify(f"The watch list is shown now, in place of the {was}: press {key} "  # type: ignore
                            "again for the value under its cursor. Nothing was changed.", timeout=5)
            return True
        if self._watch_on_screen():
            return False
        width, height = self.app.size  # type: ignore[attr-defined]
        self.app.notify(f"The watch list does not fit at {width}x{height}: make the terminal taller to "  # type: ignore
                        "see it. Nothing was changed.", severity="warning", timeout=5)
        return True
