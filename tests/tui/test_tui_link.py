"""Issue 10 item 3: the link state and the round trip tell the truth. TIMING OUT from the first
unanswered request until OFFLINE; back to ONLINE only once steady (hysteresis, client/link.py);
the figure beside ONLINE is the last single attempt's round trip, retries counted apart."""

from __future__ import annotations

import re

from tui_helpers import monitor

from hses_tui.sim import Faults, SimConfig
from hses_tui.tui.messages import LinkChanged
from reliability.freshness import drop_commands


def link_changes(mon) -> list[str]:
    return [m.state for m in mon.messages if isinstance(m, LinkChanged)]


async def test_timing_out_is_shown_before_offline_and_recovery_is_not_a_flip(tmp_path):
    async with monitor(tmp_path) as mon:
        await mon.until(lambda: "ONLINE" in mon.bar())
        start = len(link_changes(mon))
        with drop_commands(mon.sim, {0x72}):  # the status read: no answer at all
            await mon.until(lambda: "OFFLINE" in mon.bar())
            during = link_changes(mon)[start:]
        # From the first unanswered request: TIMING OUT, then OFFLINE after the misses in a row.
        assert during[:2] == ["TIMING OUT", "OFFLINE"], during
        await mon.until(lambda: "ONLINE" in mon.bar())
        after = link_changes(mon)[start + len(during):]
        # Heard again, not yet trusted: TIMING OUT first, never OFFLINE -> ONLINE in one answer.
        assert after[0] == "TIMING OUT" and after[-1] == "ONLINE", after
        log = [e.text.split(":")[0] for e in mon.app.events if e.kind == "link"]
        assert "TIMING OUT" in log


async def test_under_heavy_loss_the_bar_does_not_flip_with_every_answer(tmp_path):
    # 10 Hz and a 0.1 s timeout: the same 20 rounds at 30 % loss, each shorter (issue 14);
    # the hysteresis windows (1 s) span more rounds, and without them the bar flips every round.
    async with monitor(tmp_path, faults=Faults(loss=0.3, seed=3), interval=0.1, timeout=0.1) as mon:
        start, rounds = len(link_changes(mon)), mon.app.poller.rounds
        await mon.until(lambda: mon.app.poller.rounds >= rounds + 20, 60.0)
        changes = link_changes(mon)[max(start - 1, 0):]
        print("link changes in 20 rounds at 30 % loss:", changes)
        pairs = list(zip(changes, changes[1:]))
        assert ("OFFLINE", "ONLINE") not in pairs, changes
        assert ("ONLINE", "OFFLINE") not in pairs, changes  # always TIMING OUT in between
        # Without hysteresis the bar went ONLINE <-> TIMING OUT about every round; an answered
        # request after a miss is not "online" again until the link is steady.
        assert changes.count("ONLINE") <= 3, changes


async def test_the_round_trip_is_the_last_attempt_and_retries_are_counted_apart(tmp_path):
    async with monitor(tmp_path) as mon:
        await mon.until(lambda: "ONLINE" in mon.bar())
        with drop_commands(mon.sim, {0x72}, every=2) as dropped:  # every status read needs a retry
            await mon.until(lambda: dropped["dropped"] >= 4)
        await mon.until(lambda: "ONLINE" in mon.bar() and "retries in the last minute" in mon.bar())
        shown = re.search(r"ONLINE\s+(\d+)ms", mon.bar())
        assert shown, mon.bar()
        # The timeout is 200 ms: a read that needed a retry took longer than that, but the figure
        # is the last attempt's own round trip on loopback.
        assert int(shown.group(1)) < 100, mon.bar()
        assert re.search(r"(\d+) retries in the last minute", mon.bar())
        assert mon.app.session.retries_last_minute() >= 4


async def test_offline_the_state_line_says_last_known_and_loses_its_colours(tmp_path):
    # The controller gone: RUNNING / SERVO ON stay as last heard, and a green RUNNING read as
    # "it runs". Offline, the line says it is the last state known, dimmed, no colour of its own.
    async with monitor(tmp_path, config=SimConfig(demo=True)) as mon:
        bar = mon.app.query_one("StatusBar")
        await mon.until(lambda: "RUNNING" in mon.bar().splitlines()[1])
        assert not mon.bar().splitlines()[1].startswith("last known")
        with drop_commands(mon.sim, {0x72}):
            await mon.until(lambda: "OFFLINE" in mon.bar())
            line = bar.render().split("\n")[1]
            assert line.plain.lstrip().startswith("last known: PLAY"), line.plain
            styles = {str(span.style) for span in line.spans} | {str(line.style)}
            assert "RUNNING" in line.plain and styles <= {"dim", ""}, styles
        await mon.until(lambda: "ONLINE" in mon.bar())
        assert "last known" not in mon.bar()
