"""The app group of the fault matrix for what the screen says about its own data (issue 10
items 2-3): one read dropped while the others answer, the status read dropped (TIMING OUT before
OFFLINE, hysteresis after), and the link word under 30 % loss.

``drop_commands`` is a per-command drop: the simulator gives no answer to the robot-port
commands named (as if each of those requests were lost), everything else is answered.
"""

from __future__ import annotations

import contextlib
import re
import time
from pathlib import Path
from typing import Any, Iterator

from hses_tui.sim import Faults, RunningSimulator, SimConfig

from .common import Row, Scale, app_on, simulator, wait_until

HEADER = 32


@contextlib.contextmanager
def drop_commands(sim: RunningSimulator, commands: set[int], every: int = 1) -> Iterator[dict[str, int]]:
    """While inside, requests for ``commands`` (0x302 = the plural B read...) get no answer:
    every one of them, or (``every`` = n) the first of every n. Yields {"dropped": n, "seen": n}."""
    inner = sim.sim
    handle = inner.handle_robot
    count = {"dropped": 0, "seen": 0}

    def dropping(datagram: bytes, addr: Any) -> list[bytes]:
        if len(datagram) >= HEADER and int.from_bytes(datagram[24:26], "little") in commands:
            count["seen"] += 1
            if (count["seen"] - 1) % every == 0:
                count["dropped"] += 1
                return []
        return handle(datagram, addr)

    inner.handle_robot = dropping
    try:
        yield count
    finally:
        inner.handle_robot = handle


def header(run: Any, screen_id: str) -> str:
    """What the screen's freshness header says ("" when hidden)."""
    from textual.widgets import Static

    note = run.app.query_one(f"#{screen_id}-freshness", Static)
    return str(note.content) if note.display else ""


async def one_read_dropped(folder: Path, scale: Scale) -> Row:
    """Variables screen: the plural B read (0x302) dropped while status reads answer."""
    fault, done = "one read dropped", "Variables screen; the plural B read (0x302) gets no answer, status answers"
    figures: dict[str, Any] = {}
    async with simulator(SimConfig(motion=False)) as sim:
        async with app_on(sim, folder, interval=0.25) as run:
            await run.show("variables")
            panel = run.app.panel("variables")
            table = panel.query_one("#var-table")
            # A page holds as many rows as the table shows (screens/named_pages.py): wait for it.
            await run.until(lambda: table.row_count > 0 and table.row_count == panel.page
                            and len(panel.values) == panel.page, 10.0, "no variable page")
            before = panel.page
            with drop_commands(sim, {0x302}) as count:
                t0 = time.monotonic()
                await run.until(lambda: "STALE" in header(run, "variables"), 10.0, "never said STALE")
                figures["t_panel_stale"] = time.monotonic() - t0

                # The reason names the page read that got no answer. A page is as many rows as the
                # table shows, and the header takes a line when it shows (22 rows, 21 with it): the
                # page before the drop, the page now or the rows held (a header shown a moment
                # before the drop, STALE by age under load, made the page 21); a plural B read is
                # of an even count (PROTOCOL.md §6: 21 rows are the B000-B021 read). STALE alone
                # (by age) may come before the reason under load: wait for the reason.
                def why() -> bool:
                    said = re.search(r"no answer to the B000-B(\d{3}) read", header(run, "variables"))
                    pages = {before, panel.page, table.row_count}
                    return said is not None and int(said.group(1)) + 1 in pages | {p + p % 2 for p in pages}

                try:
                    await run.until(why, 10.0)
                except AssertionError:
                    pass
                figures["header"] = header(run, "variables")
                figures["page"] = (before, panel.page, table.row_count, len(panel.values))
                figures["says why"] = why()
                figures["dimmed"] = panel.has_class("-stale-part")
                try:  # the bar's age is the oldest visible part's: STALE once past a few rounds
                    await run.until(lambda: "STALE" in run.bar(), 10.0)
                    figures["t_bar_stale"] = time.monotonic() - t0
                except AssertionError:
                    figures["t_bar_stale"] = None
                figures["bar"] = run.bar().splitlines()[0]
                figures["bar says STALE"] = "STALE" in figures["bar"]
                figures["link while the read is dropped"] = next(
                    (w for w in ("ONLINE", "TIMING OUT", "OFFLINE") if w in figures["bar"]), "?")
                figures["dropped"] = count["dropped"]
            t1 = time.monotonic()
            await run.until(lambda: not header(run, "variables") and not panel.has_class("-stale-part"), 10.0,
                            "never fresh again")
            figures["t_fresh_again"] = time.monotonic() - t1
    ok = bool(figures["says why"] and figures["dimmed"] and figures["bar says STALE"]
              and figures["link while the read is dropped"] != "OFFLINE")
    bar_stale = f"{figures['t_bar_stale']:.2f} s" if figures["t_bar_stale"] is not None else "never"
    result = (f"panel STALE after {figures['t_panel_stale']:.2f} s, says why: {figures['says why']}, dimmed: "
              f"{figures['dimmed']}; bar STALE after {bar_stale} (link {figures['link while the read is dropped']}); "
              "fresh again "
              f"{figures['t_fresh_again']:.2f} s after the drop ends ({figures['dropped']} requests dropped)")
    return Row(fault, done, result, ok, figures)


def _link_changes(run: Any) -> list[str]:
    from hses_tui.tui.messages import LinkChanged

    return [m.state for m in run.messages if isinstance(m, LinkChanged)]


async def status_read_dropped(folder: Path, scale: Scale) -> Row:
    """The status read (0x72) gets no answer: TIMING OUT from the first miss, then OFFLINE; after,
    TIMING OUT again before ONLINE (hysteresis, client/link.py)."""
    fault, done = "status read dropped", "app at 10 Hz; the status read (0x72) unanswered, then answered again"
    figures: dict[str, Any] = {}
    async with simulator(SimConfig(motion=False)) as sim:
        async with app_on(sim, folder) as run:
            await run.until(lambda: "ONLINE" in run.bar(), 10.0)
            start = len(_link_changes(run))
            with drop_commands(sim, {0x72}):
                t0 = time.monotonic()
                await run.until(lambda: "TIMING OUT" in _link_changes(run)[start:], 10.0, "no TIMING OUT")
                figures["t_timing_out"] = time.monotonic() - t0
                await run.until(lambda: "OFFLINE" in run.bar(), 10.0, "never OFFLINE")
                figures["t_offline"] = time.monotonic() - t0
            during = _link_changes(run)[start:]
            t1 = time.monotonic()
            await run.until(lambda: "ONLINE" in run.bar(), 20.0, "never ONLINE again")
            figures["t_online_again"] = time.monotonic() - t1
            figures["during"] = during
            figures["after"] = _link_changes(run)[start + len(during):]
    ok = figures["during"][:2] == ["TIMING OUT", "OFFLINE"] and figures["after"][:1] == ["TIMING OUT"]
    result = (f"TIMING OUT shown {figures['t_timing_out']:.2f} s after the drop began, OFFLINE "
              f"{figures['t_offline']:.2f} s; after: {' -> '.join(figures['after'])} "
              f"(ONLINE {figures['t_online_again']:.2f} s after the first answer)")
    return Row(fault, done, result, ok, figures)


async def lossy_link(folder: Path, scale: Scale) -> Row:
    """30 % loss each way at 10 Hz: how often does the bar change its link word?"""
    rounds = 100 if scale.slow_app_checks else 40
    fault, done = "30 % loss (link word)", f"app at 10 Hz for {rounds} poll rounds, 30 % of requests and answers lost"
    async with simulator(SimConfig(motion=False), Faults(loss=0.3, seed=5)) as sim:
        async with app_on(sim, folder, wait_status=False) as run:
            await run.until(lambda: run.app.poller is not None, 10.0)
            start = len(_link_changes(run))
            first, t0 = run.app.poller.rounds, time.monotonic()
            await run.until(lambda: run.app.poller.rounds >= first + rounds, 120.0)
            seconds = time.monotonic() - t0
            changes = _link_changes(run)[max(start - 1, 0):]
    pairs = list(zip(changes, changes[1:]))
    jumps = pairs.count(("OFFLINE", "ONLINE")) + pairs.count(("ONLINE", "OFFLINE"))
    figures = {"changes": len(changes) - 1 if start else len(changes), "seconds": seconds,
               "OFFLINE<->ONLINE jumps": jumps, "to ONLINE": changes.count("ONLINE"),
               "to OFFLINE": changes.count("OFFLINE")}
    per_minute = figures["changes"] / seconds * 60 if seconds else 0.0
    ok = jumps == 0
    result = (f"{figures['changes']} changes of the link word in {seconds:.1f} s ({per_minute:.0f}/min): "
              f"to ONLINE {figures['to ONLINE']}, to OFFLINE {figures['to OFFLINE']}, "
              f"OFFLINE<->ONLINE without TIMING OUT between: {jumps}")
    return Row(fault, done, result, ok, figures)


async def freshness_rows(scale: Scale, folder: Path) -> list[Row]:
    rows = []
    for scenario in (one_read_dropped, status_read_dropped, lossy_link):
        sub = folder / scenario.__name__
        sub.mkdir(parents=True, exist_ok=True)
        rows.append(await scenario(sub, scale))
    return rows
