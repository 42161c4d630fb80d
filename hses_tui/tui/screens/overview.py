"""The Dashboard's alarms-first banner, watch list and trends (issue 11 §1, §3, §5, §6), as a mixin
so that dashboard.py keeps the status bits, job and axes.

- The banner (widgets/alarm_banner.py) is the Dashboard's first line at every size.
- The watch list (widgets/watch_list.py) is one session read, "watch"; its items come from the
  profile's ``watch`` in the config file and are saved back there (hses_tui/watch_config.py) when
  the operator adds (``w`` on any screen), removes or moves one.
- The trends (widgets/trends.py) take a sample from each good torque, job (speed override) and
  watch read (tui/trend_series.py); ``v`` opens the Trends view (screens/trends.py).
- Which of them show at each size (beside the axes from 118 columns, one at a time under them
  below that, ``l``): screens/dashboard_layout.py.
"""

from __future__ import annotations

import time
from typing import Any

from textual.app import ComposeResult
from textual.binding import Binding

from hses_tui.config import ConfigError
from hses_tui.protocol import InvalidRequest

from ..trend_series import SPACING, Trends
from ..values import Unavailable
from ..watch_items import Item, numeric, parse_item, parse_items, read_items
from ..widgets.alarm_banner import AlarmBanner
from ..widgets.panel_switch import PanelSwitch
from ..widgets.trends import TrendPanel
from ..widgets.watch_list import WatchList
from .dashboard_layout import SizeLayout

#: The part whose reads each kind of trend samples.
TREND_PART = {"speed": "job", "torque": "torque", "watch": "watch"}



class Overview(SizeLayout):
    """Mixed into the Dashboard (before Panel); which panels show at each size: SizeLayout."""

    OVERVIEW_BINDINGS = [
        Binding("v", "trends", "Trends"),
        Binding("e", "watch_edit", "Edit the watched value under the cursor", show=False),
        Binding("d,delete", "watch_remove", "Remove it from the watch list", show=False),
        Binding("shift+up", "watch_move(-1)", "Move it up the watch list", show=False),
        Binding("shift+down", "watch_move(1)", "Move it down the watch list", show=False),
        Binding("l", "lower_next", "Below 118 columns: show the next of trends, watch list, job listing",
                show=False),
    ]

    trends: Trends

    # ------------------------------------------------------------------ layout
    def _part(self, kind: type) -> Any:
        """The Dashboard's banner, watch list or trend panel (looked up once: this runs every round)."""
        found = self.__dict__.setdefault("_overview_parts", {})
        if kind not in found:
            found[kind] = self.query_one(kind)  # type: ignore[attr-defined]
        return found[kind]

    def compose_banner(self) -> ComposeResult:
        yield AlarmBanner(id="alarm-banner")

    def compose_watch(self) -> ComposeResult:
        yield WatchList(id="watch-list")

    def compose_trends(self) -> ComposeResult:
        yield TrendPanel(id="trends")

    def compose_switch(self) -> ComposeResult:
        yield PanelSwitch(id="dash-switch")

    def overview_mount(self) -> None:
        self._follow_session()

    def _follow_session(self) -> None:
        """Trends, watched values and the watch list belong to one session: when the app shows
        another one (a fleet's member, tui/fleet.py), nothing of the previous one stays on screen."""
        session = self.hses.session  # type: ignore[attr-defined]
        if getattr(self, "_session_seen", None) is session:
            return
        self._session_seen = session
        self.trends = Trends()
        self._trend_paint = -1.0
        self._said = set()
        watch = self._part(WatchList)
        watch.values, watch.read_at = {}, {}
        settings = getattr(self.app, "settings", None)  # type: ignore[attr-defined]
        items, problems = parse_items(getattr(settings, "watch", ()) or ())
        watch.items = items
        watch.on_change = self._save_watch
        watch._head()
        watch.refresh_rows(None)
        for problem in problems:
            self.app.notify(f"watch list in the config file: {problem}", severity="warning",  # type: ignore
                            markup=False, timeout=8)
        self.show_alarms(list(session.alarms))
        self._show_lower()

    # ------------------------------------------------------------------ alarms first
    def show_alarms(self, alarms: list[Any]) -> None:
        from .alarms import sub_code

        status = self.hses.session.status  # type: ignore[attr-defined]
        self._part(AlarmBanner).show(alarms, status, sub_code)  # type: ignore[attr-defined]

    def overview_status(self, status: Any) -> None:
        self._part(AlarmBanner).show(self.hses.session.alarms, status,  # type: ignore[attr-defined]
                                         _sub_code())

    # ------------------------------------------------------------------ freshness
    def parts(self) -> dict[str, str]:
        parts = dict(super().parts())  # type: ignore[misc]
        if self._part(WatchList).items:  # type: ignore[attr-defined]
            parts["watch"] = "#watch-list"
        session = self.hses.session  # type: ignore[attr-defined]
        status = session.status
        # The list is read while the bits say so, and once more after: while the banner still
        # lists an alarm (that read failed), it is as old as the list's last good read.
        if status is not None and (status.alarm or status.error) or session.alarms:
            parts["alarms"] = "#alarm-banner"
        return parts

    def show_freshness(self, notes: dict[str, str]) -> None:
        self._follow_session()
        super().show_freshness(notes)  # type: ignore[misc]
        job = getattr(self, "_parts", {}).get("job")
        if job is not None and job.job is None:  # the job read refused: the listing's line is not current
            self.query_one("#job-listing").add_class("-stale-part")  # type: ignore[attr-defined]
        now = self.hses.session.clock.monotonic()  # type: ignore[attr-defined]
        self._part(WatchList).refresh_rows(now)  # type: ignore[attr-defined]
        painted = time.monotonic()  # the real time: a test's fixed session clock stands still
        panel = self._part(TrendPanel)
        rows_change = panel.keys != self.trend_keys()
        if rows_change or painted - self._trend_paint >= SPACING:  # a trend gains at most a sample so often
            self._trend_paint = painted
            self._paint_trends(now)
        else:
            panel.show_latest(self.trends)  # the number beside it is the latest read, at every paint
        # A trend's latest value is as old as its part's read: it dims with it (issue 10 item 2),
        # and by itself when its latest read brought no value ("- refused").
        for key, row in panel.rows().items():
            series = self.trends.get(key)
            row.set_class(bool(notes.get(TREND_PART.get(key.split(" ")[0], "")))
                          or (series is not None and series.last is None), "-stale-part")

    # ------------------------------------------------------------------ the watch list
    async def read_watch(self, client: Any) -> dict[str, Any]:
        items = list(self._part(WatchList).items)  # type: ignore[attr-defined]
        return await read_items(client, items) if items else {}

    def overview_read(self, key: str, data: Any) -> bool:
        """Take what the Dashboard's reads brought for the trends; True when ``key`` was the watch list's."""
        self._follow_session()
        session = self.hses.session  # type: ignore[attr-defined]
        at = session.reading(key).at
        if at is None:
            return key == "watch"
        if key == "watch":
            if not isinstance(data, dict):
                return True  # a replay's round carries no watch list
            watch = self._part(WatchList)
            watch.show_values(data, at, session.clock.monotonic())
            for item in watch.items:
                value = data.get(str(item))
                number = numeric(value)
                if number is not None:
                    self.trends.add(f"watch {item}", at, number, label=str(item))
                elif isinstance(value, Unavailable):  # refused this round: its old number is not the latest
                    self.trends.missing(f"watch {item}", at, "refused")
            return True
        if getattr(data, "group", None) != self.group:  # type: ignore[attr-defined]
            return False  # read before the operator switched groups: not this group's trend
        if key == "torque":
            torque = getattr(data, "torque", None)
            names = (self._names or (None,))[0] or ()  # type: ignore[attr-defined]
            for axis in range(8):
                value = torque.axis(axis) if torque is not None else None
                if value is not None and axis < len(names) and names[axis]:
                    self.trends.add(f"torque {axis}", at, value, "%", label=f"torque {names[axis]}")
                elif value is None:  # refused, or an axis a short answer did not carry (§5.8)
                    self.trends.missing(f"torque {axis}", at, "refused" if torque is None else "no value")
        if key == "job":
            job = getattr(data, "job", None)
            if job is not None:
                self.trends.add("speed", at, job.speed_override_percent, "%", label="speed")
            else:
                self.trends.missing("speed", at, "refused")
        return False

    def trend_keys(self) -> list[str]:
        watched = [f"watch {item}" for item in self._part(WatchList).items]  # type: ignore[attr-defined]
        return [k for k in ["speed", *self.trends.keys("torque "), *watched] if k in self.trends.series]

    def _paint_trends(self, now: float) -> None:
        keys = self.trend_keys()
        self._part(TrendPanel).show(self.trends, keys, now=now)  # type: ignore[attr-defined]

    #: What was said once already (a toast repeated at every add, move or removal is noise).
    _said: set[str] = set()

    def _save_watch(self, texts: list[str]) -> str:
        """Save the list in the profile; a note for the toast of the change ("" for none)."""
        self.hses.poll_now()  # type: ignore[attr-defined]
        self.trends.drop(k for k in self.trends.keys("watch ") if k[6:] not in texts)
        self._show_lower()
        settings = getattr(self.app, "settings", None)  # type: ignore[attr-defined]
        if settings is None:
            return ""
        settings.watch = tuple(texts)
        said = self.__dict__.setdefault("_said", set())
        profile, path = getattr(settings, "profile", ""), getattr(settings, "config_file", None)
        if not profile or path is None:
            if "session only" in said:
                return ""
            said.add("session only")
            return "kept for this session only: start with --profile NAME to save it in the config file"
        from hses_tui.watch_config import save_watch

        try:
            save_watch(path, profile, texts)
        except ConfigError as error:
            self.app.notify(f"The watch list was not saved: {error}", severity="warning",  # type: ignore
                            markup=False, timeout=8)
            return ""
        # The exporter reads the same key and refuses what it cannot export: say so now, not when
        # `hses-tui export` next fails to start for this profile.
        from hses_tui.export.watch import parse_watch

        refused = []
        for text in texts:
            try:
                parse_watch([text])
            except InvalidRequest:
                if f"refused {text}" not in said:  # once per value, not at every later change
                    said.add(f"refused {text}")
                    refused.append(text)
        if refused:
            self.app.notify(f"Saved in [controllers.{profile}] watch. Note: `hses-tui export` exports "  # type: ignore
                            f"only B, I, D, R, M and IO addresses and will refuse {', '.join(refused)} "
                            "there.", severity="warning", markup=False, timeout=8)
        return ""

    def action_watch_edit(self) -> None:
        if not self._watch_hidden("e"):
            self._part(WatchList).edit_selected()  # type: ignore[attr-defined]

    def action_watch_remove(self) -> None:
        if not self._watch_hidden("d"):
            self._tell(self._part(WatchList).remove_selected(), 3)

    def action_watch_move(self, step: int) -> None:
        if not self._watch_hidden("shift+up" if step < 0 else "shift+down"):
            self._tell(self._part(WatchList).move_selected(step), 4)  # the move shows: only a note

    def _tell(self, words: str, timeout: float) -> None:
        """One toast for one change (the change and, once, where the list is kept)."""
        if words:
            self.app.notify(words[0].upper() + words[1:], timeout=timeout, markup=False)  # type: ignore

    def on_data_table_row_selected(self, event: Any) -> None:
        if event.data_table.id == "watch-table":
            self.action_watch_edit()

    def watch(self, item: Item) -> None:
        """``w``: pin ``item``; below 118 columns the watch list is the panel shown from now on."""
        words = self._part(WatchList).add(item)
        self._lower = "watch"
        self._show_lower()
        self._tell(words, 4)

    def on_names(self, names: Any) -> None:
        watch = self._part(WatchList)
        watch.names = names
        watch.refresh_rows(self.hses.session.clock.monotonic())  # type: ignore[attr-defined]

    def action_trends(self) -> None:
        from .trends import TrendView

        session = self.hses.session  # type: ignore[attr-defined]
        self.app.push_screen(TrendView(self.trends, self.trend_keys(), session.clock,  # type: ignore
                                       lambda key: session.freshness(TREND_PART.get(key.split(" ")[0], key))))


def _sub_code() -> Any:
    from .alarms import sub_code
    return sub_code


def add_to_watch(panel: Any) -> None:
    """``w`` on any screen: the value under the cursor (``watch_target``), else ask which."""
    target = panel.watch_target()
    dashboard = panel.app.query_one("#dashboard-panel")
    if target is not None:
        dashboard.watch(target)
        return

    def check(text: str) -> str:
        if not text.strip():  # the D010 shown is a placeholder, not a value
            return "Type what to watch: a variable (D010), a register (M010), an I/O byte (IO1001) or a signal (#20010)."
        try:
            parse_item(text)
        except InvalidRequest as error:
            return str(error)
        return ""

    def chosen(text: str | None) -> None:
        if text:
            dashboard.watch(parse_item(text))

    from .dialogs import Prompt

    panel.app.push_screen(Prompt("Watch a value", "Pin to the Dashboard's watch list (D010, P005, M010, "
                                 "IO1001 or a signal #20010):", check=check, placeholder="D010"), chosen)
