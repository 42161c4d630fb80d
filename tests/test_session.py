"""The per-controller session without any UI: ages per panel, updates applied from elsewhere,
and a real poll loop against the simulator over loopback."""

from __future__ import annotations

import asyncio
from types import SimpleNamespace

from sim_helpers import running_sim, wait_until

from hses_tui.client import ClientConfig, HSESClient, Permissions
from hses_tui.protocol import VarType
from hses_tui.session import (AlarmsRead, ControllerSession, Event, FixedClock, PanelRead, ReadFailed,
                              Reading, StatusRead)
from hses_tui.sim import SimConfig


def test_a_reading_knows_its_age_and_why_it_is_stale() -> None:
    r = Reading()
    assert r.age(10.0) is None and r.stale(10.0, 2.0) and r.describe(10.0, 2.0) == "NOT READ YET"
    r = r.good(5, at=10.0)
    assert r.age(11.5) == 1.5 and not r.stale(11.5, 2.0) and r.describe(11.5, 2.0) == ""
    assert r.stale(12.5, 2.0) and r.describe(22.0, 2.0) == "STALE 12 s"
    r = r.failed("no answer to the B000-B015 read", at=11.0)
    assert r.value == 5 and r.stale(11.0, 2.0)  # a failed read is stale at once, the value kept
    assert r.describe(22.0, 2.0) == "STALE 12 s: no answer to the B000-B015 read"
    assert r.good(6, at=23.0).ok


def test_a_session_without_a_client_is_fed_by_updates() -> None:
    clock = FixedClock()
    session = ControllerSession("replayed", clock=clock)
    seen: list = []
    session.subscribe(seen.append)
    now = clock.monotonic()
    status = SimpleNamespace(alarm=True)
    session.apply(StatusRead(status, 1.5, now))
    session.apply(PanelRead("variables", [1, 2], now))
    alarm = SimpleNamespace(code=1234, data=1, time="2026/01/01 08:00", name="TEST", empty=False)
    session.apply(AlarmsRead((alarm,), now))
    assert session.status is status and session.rtt_ms == 1.5 and session.alarms == [alarm]
    assert [e.text for e in seen if isinstance(e, Event)] == ["raised 1234 TEST (sub 1, 2026/01/01 08:00)"]
    clock.advance(5)
    session.apply(StatusRead(status, 1.0, clock.monotonic()))
    session.apply(ReadFailed("variables", "no answer to the B000-B015 read", clock.monotonic()))
    assert not session.stale("status") and session.stale("variables")
    assert session.freshness("variables") == "STALE 5 s: no answer to the B000-B015 read"
    assert session.oldest_age(["status", "variables"]) == 5.0
    session.apply(AlarmsRead((), clock.monotonic()))
    assert session.events[-1].text == "cleared 1234 TEST" and session.alarms == []
    assert session.actions.refusal("control", "HOLD").startswith("HOLD: refused")


async def test_the_poll_loop_keeps_each_panel_age_apart() -> None:
    async with running_sim(SimConfig(motion=False)) as sim:
        host, port = sim.robot_address
        _, file_port = sim.file_address
        client = HSESClient(ClientConfig(host=host, robot_port=port, file_port=file_port, timeout=0.1,
                                         retries=1, retry_delay=0.0), permissions=Permissions())
        async with client:
            session = ControllerSession("cell", client, interval=0.1)
            failing = {"on": False}

            async def page(c):
                if failing["on"]:
                    from hses_tui.client import Unreachable
                    raise Unreachable("no answer", "read B000-B015")
                return await c.read_range(VarType.B, 0, 16)

            session.register("variables", page)
            task = asyncio.create_task(session.run())
            try:
                await wait_until(lambda: session.reading("variables").ok and session.info is not None)
                assert session.link == "ONLINE" and len(session.reading("variables").value) == 16
                failing["on"] = True
                await wait_until(lambda: session.reading("variables").problem)
                await wait_until(lambda: session.reading("status").at > session.reading("variables").at)
                assert session.stale("variables") and not session.stale("status")
                assert "no answer to the B000-B015 read" in session.freshness("variables")
            finally:
                task.cancel()
                await asyncio.gather(task, return_exceptions=True)
