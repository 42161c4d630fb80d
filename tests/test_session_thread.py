"""The session's poll rounds on a worker thread with the blocking driver (issue 14,
session/poll_thread.py): the same updates as the asyncio poller, one hand-over per round, a lost
answer is a failure update, stopping is prompt even in a request, and the operator's actions stay
on the session's own client (HOLD is not queued behind a round).

Real UDP on loopback against the simulator; every wait is a condition with a deadline."""

from __future__ import annotations

import asyncio
import threading

import pytest
from sim_helpers import running_sim, wait_until

from hses_tui.client import ClientConfig, HSESClient, Permissions
from hses_tui.protocol import VarType
from hses_tui.session import (ControllerSession, Detected, Event, FixedClock, LinkChanged, PanelRead,
                              ReadFailed, StatusRead)
from hses_tui.session.poll_thread import ThreadPoller
from hses_tui.sim import Faults, SimConfig


def _client(sim, timeout: float = 0.2, retries: int = 1, **permissions) -> HSESClient:
    host, port = sim.robot_address
    _, file_port = sim.file_address
    return HSESClient(ClientConfig(host=host, robot_port=port, file_port=file_port, timeout=timeout,
                                   retries=retries, retry_delay=0.0), permissions=Permissions(**permissions))


def _poll_threads() -> list[threading.Thread]:
    return [t for t in threading.enumerate() if t.name.startswith("poll ")]


async def _stop(task: asyncio.Task) -> None:
    task.cancel()
    await asyncio.gather(task, return_exceptions=True)


async def _rounds(sim, driver: str, count: int) -> list[list]:
    """The updates of the first ``count`` rounds of a session (a round starts with its status)."""
    clock = FixedClock()  # every `at` and round trip the same in both runs
    async with _client(sim) as client:
        session = ControllerSession("cell", client, clock, interval=0.1, driver=driver)
        seen: list = []
        session.subscribe(seen.append)
        session.register("variables", lambda c: c.read_range(VarType.B, 0, 16))
        # Refused by the controller every round (no such control group): a failure update.
        session.register("base", lambda c: c.read_position("B1"))
        task = asyncio.create_task(session.run())
        try:
            await wait_until(lambda: sum(isinstance(u, StatusRead) for u in seen) > count, timeout=20)
        finally:
            await _stop(task)
    rounds: list[list] = []
    for update in seen:
        if not rounds or (isinstance(update, StatusRead) and any(isinstance(u, StatusRead) for u in rounds[-1])):
            rounds.append([])
        rounds[-1].append(update)
    return rounds[:count]


async def test_the_thread_delivers_the_same_updates_as_the_asyncio_poller() -> None:
    async with running_sim(SimConfig(motion=False)) as sim:
        sim.state.raise_alarm(4100, "OVERRUN(ROBOT)", data=1, time="2026/01/01 08:00")
        on_loop = await _rounds(sim, "asyncio", 3)
        on_thread = await _rounds(sim, "thread", 3)
    assert on_thread == on_loop
    first = on_thread[0]
    assert any(isinstance(u, LinkChanged) and u.state == "ONLINE" for u in first)
    assert any(isinstance(u, Detected) for u in first)
    kinds = {(type(u).__name__, getattr(u, "panel", "")) for r in on_thread for u in r}
    assert {("AlarmsRead", ""), ("PanelRead", "variables"), ("ReadFailed", "base")} <= kinds
    assert not _poll_threads()


async def test_a_round_is_handed_over_in_one_call_and_applied_in_order() -> None:
    async with running_sim(SimConfig(motion=False)) as sim:
        async with _client(sim) as client:
            session = ControllerSession("cell", client, interval=0.1, driver="thread")
            poller = session.poller
            assert isinstance(poller, ThreadPoller)
            batches: list[list] = []
            take = poller._take
            poller._take = lambda batch: (batches.append(list(batch)), take(batch))  # type: ignore[method-assign]
            session.register("variables", lambda c: c.read_range(VarType.B, 0, 16))
            task = asyncio.create_task(session.run())
            try:
                await wait_until(lambda: len([b for b in batches if isinstance(b[0], StatusRead)]) >= 4)
            finally:
                await _stop(task)
    # The first hand-over ends at the link's first change (ONLINE, handed at once); after that
    # one call per round, holding the whole round: status, then the registered read.
    assert [type(u) for u in batches[0]] == [LinkChanged]
    for batch in batches[2:4]:
        assert [type(u) for u in batch] == [StatusRead, PanelRead]
    assert session.reading("variables").ok and session.link == "ONLINE"


async def test_a_lost_answer_is_a_failure_update_never_a_value() -> None:
    faults = Faults()
    async with running_sim(SimConfig(motion=False), faults) as sim:
        async with _client(sim, timeout=0.05, retries=1) as client:
            session = ControllerSession("cell", client, interval=0.1, driver="thread")
            session.register("variables", lambda c: c.read_range(VarType.B, 0, 16))
            seen: list = []
            session.subscribe(seen.append)
            task = asyncio.create_task(session.run())
            try:
                await wait_until(lambda: session.reading("variables").ok)
                good = session.reading("variables").value
                faults.robot_port_silent = True
                mark = len(seen)
                await wait_until(lambda: session.link == "OFFLINE", timeout=10)
                after = seen[mark:]
                failed = [u for u in after if isinstance(u, ReadFailed)]
                assert failed and all(u.panel == "status" for u in failed)
                assert not [u for u in after if isinstance(u, (StatusRead, PanelRead))]
                assert session.stale("status") and "no answer" in session.freshness("status")
                assert session.reading("variables").value == good  # kept, not replaced
                faults.robot_port_silent = False
                await wait_until(lambda: session.reading("status").ok, timeout=10)
            finally:
                await _stop(task)
    assert not _poll_threads()


async def test_stopping_is_prompt_between_rounds_and_in_a_request() -> None:
    faults = Faults()
    async with running_sim(SimConfig(motion=False), faults) as sim:
        # Between rounds: the longest interval (10 s) is not waited out.
        async with _client(sim) as client:
            session = ControllerSession("cell", client, interval=10.0, driver="thread")
            task = asyncio.create_task(session.run())
            await wait_until(lambda: session.reading("status").ok)
            task.cancel()
            await wait_until(task.done, timeout=2.0, message="the poll thread waited out its interval")
            assert not _poll_threads()
        # In a request: the controller is silent and the timeout is 30 s; the thread is waiting
        # in recvfrom for the status answer when the session stops.
        faults.robot_port_silent = True
        async with _client(sim, timeout=30.0, retries=0) as client:
            session = ControllerSession("cell", client, interval=0.1, driver="thread")
            task = asyncio.create_task(session.run())
            await wait_until(lambda: faults.stats["silent_drop"] >= 1)
            task.cancel()
            await wait_until(task.done, timeout=2.0, message="the poll thread waited out its timeout")
            assert not _poll_threads()
            assert not session.reading("status").ok  # no value came out of the interrupted read


async def test_pause_interval_wake_and_register_stay_live() -> None:
    async with running_sim(SimConfig(motion=False)) as sim:
        async with _client(sim) as client:
            session = ControllerSession("cell", client, interval=10.0, driver="thread")
            seen: list = []
            session.subscribe(seen.append)
            task = asyncio.create_task(session.run())
            try:
                await wait_until(lambda: session.reading("status").ok)
                # Registering wakes the thread at once (the interval is 10 s).
                session.register("variables", lambda c: c.read_range(VarType.B, 0, 4))
                await wait_until(lambda: session.reading("variables").ok, timeout=3.0)
                # Unregistered: the next rounds read the status only.
                # (A round is applied in one call: once its status is seen, all of it is.)
                mark = len(seen)
                session.unregister("variables")
                session.poll_now()
                await wait_until(lambda: any(isinstance(u, StatusRead) for u in seen[mark:]), timeout=3.0)
                assert not [u for u in seen[mark:] if isinstance(u, PanelRead)]
                # Paused, then resumed: resuming wakes the thread at once.
                session.pause(True)
                assert session.poller.paused
                rounds = session.poller.rounds
                session.pause(False)
                await wait_until(lambda: session.poller.rounds > rounds, timeout=3.0)
                assert session.set_interval(0.2) == 0.2 and session.poller.interval == 0.2
            finally:
                await _stop(task)


async def test_the_operators_hold_goes_out_while_a_round_is_under_way() -> None:
    async with running_sim(SimConfig(motion=False)) as sim:
        async with _client(sim, control=True, writes=True) as client:
            session = ControllerSession("cell", client, interval=0.1, driver="thread")
            sim.state.set_mode("PLAY", remote=True)
            in_read, release = threading.Event(), threading.Event()

            async def slow(c):
                in_read.set()
                release.wait(10.0)  # a round held up on the poll thread (a slow controller)
                return await c.read_range(VarType.B, 0, 4)

            session.register("slow", slow)
            task = asyncio.create_task(session.run())
            try:
                await wait_until(in_read.is_set)
                outcome = await session.actions.control("HOLD", lambda: client.set_hold(True))
                assert outcome.done and sim.state.hold_command  # while the round still waits
                assert not release.is_set()
                # A write is sent once on the session's client and read back.
                sent = client.stats.sent
                outcome = await session.actions.write_checked(
                    "B005", sim.state.b[5], 7, lambda: client.read_variable(VarType.B, 5),
                    lambda: client.write_variable(VarType.B, 5, 7), 7)
                assert outcome.done and sim.state.b[5] == 7
                assert client.stats.sent == sent + 3  # re-read, write, read back: nothing resent
                # The poll thread's own client may not write (reads only).
                assert not session.poll_client.permissions.writes
                assert session.poll_client is not client
            finally:
                release.set()
                await _stop(task)
    assert any(isinstance(e, Event) and e.kind == "control" for e in session.events)


class _CountedEvent(threading.Event):
    """Counts the waits without a timeout: the paused thread's."""

    def __init__(self) -> None:
        super().__init__()
        self.waits = 0

    def wait(self, timeout=None):
        if timeout is None:
            self.waits += 1
        return super().wait(timeout)


async def test_a_paused_thread_waits_without_spinning_when_woken() -> None:
    async with running_sim(SimConfig(motion=False)) as sim:
        async with _client(sim) as client:
            session = ControllerSession("cell", client, interval=0.1, driver="thread")
            session.poller._wake = wake = _CountedEvent()
            task = asyncio.create_task(session.run())
            try:
                await wait_until(lambda: session.reading("status").ok)
                session.pause(True)
                await wait_until(lambda: wake.waits > 0)  # the thread waits, paused
                rounds, waits = session.poller.rounds, wake.waits
                # A wake-up while paused (registering a read does one) is taken and cleared: no
                # round, and the thread waits again instead of looping on an Event left set.
                session.register("variables", lambda c: c.read_range(VarType.B, 0, 4))
                await wait_until(lambda: wake.waits > waits)
                assert not wake.is_set()
                assert session.poller.rounds == rounds and not session.reading("variables").ok
                session.pause(False)
                await wait_until(lambda: session.reading("variables").ok, timeout=3.0)
            finally:
                await _stop(task)


def test_an_unknown_driver_is_refused() -> None:
    with pytest.raises(ValueError, match="poll driver"):
        ControllerSession("cell", driver="fibres")


async def test_a_poll_connection_that_cannot_be_made_is_a_problem_not_a_crash() -> None:
    # The thread makes its own client: a name that does not resolve is said, the session keeps
    # running (no value, every panel "not read yet") until it is stopped.
    from types import SimpleNamespace

    twin = SimpleNamespace(config=ClientConfig(host="no-such-host.invalid"), info=None,
                           address="no-such-host.invalid:10040")
    session = ControllerSession("cell", twin, interval=0.1, driver="thread")
    task = asyncio.create_task(session.run())
    try:
        await wait_until(lambda: session.problem, timeout=30.0)
        assert "opening the poll thread's connection" in session.problem
        assert not task.done() and session.freshness("status") == "NOT READ YET"
    finally:
        await _stop(task)
    assert not _poll_threads()


async def test_hold_is_not_queued_behind_a_poll_read_waiting_on_a_silent_controller() -> None:
    # Every request is lost: the poller's status read waits out 3 attempts of 2 s. The operator's
    # HOLD goes out on the session's own client at once. (With driver="asyncio", one client and
    # one request in flight, it goes out beside the poller's read after stop_wait, 0.1 s:
    # tests/test_client_stop_first.py; before df18d2c it waited for that read to give up.)
    faults = Faults(request_loss=1.0)
    async with running_sim(SimConfig(motion=False), faults) as sim:
        async with _client(sim, timeout=2.0, retries=2, control=True) as client:
            session = ControllerSession("cell", client, interval=0.1, driver="thread")
            task = asyncio.create_task(session.run())
            try:
                await wait_until(lambda: faults.stats["lost_request"] >= 1)  # the poll read is out
                sent = client.stats.sent
                hold = asyncio.create_task(session.actions.control("HOLD", lambda: client.set_hold(True)))
                await wait_until(lambda: client.stats.sent > sent, timeout=1.5,
                                 message="HOLD waited behind the poller's read")
                outcome = await hold
                assert outcome.unknown and not outcome.done  # lost: outcome unknown, not resent
                assert client.stats.sent == sent + 1
            finally:
                await _stop(task)


async def test_a_rounds_reads_are_plain_calls_not_coroutines() -> None:
    """The poll thread's requests take the blocking driver's plain-function path (no coroutine
    per request, issue 14): a read asked of its client in a round is a plain call, and the
    round's values still come (its stop is the channel's interrupt hook, tested above)."""
    async with running_sim(SimConfig(motion=False)) as sim:
        async with _client(sim) as client:
            session = ControllerSession("cell", client, interval=0.1, driver="thread")
            kinds: list[bool] = []

            def probe(c):
                awaitable = c.read_status()
                kinds.append(asyncio.iscoroutine(awaitable))
                return awaitable

            session.register("probe", probe)
            task = asyncio.create_task(session.run())
            try:
                await wait_until(lambda: len(kinds) >= 2 and session.reading("probe").ok)
            finally:
                await _stop(task)
            assert not any(kinds), "the poll thread's reads were coroutines (burst mode)"


def _sockets() -> set[str]:
    """The sockets this process holds (Linux: /proc/self/fd)."""
    import os

    held = set()
    for fd in os.listdir("/proc/self/fd"):
        try:
            target = os.readlink(f"/proc/self/fd/{fd}")
        except OSError:
            continue  # closed meanwhile (the listing's own fd)
        if target.startswith("socket:"):
            held.add(target)
    return held


@pytest.mark.skipif(not __import__("os").path.isdir("/proc/self/fd"), reason="needs /proc")
async def test_the_poll_thread_opens_the_robot_port_only() -> None:
    """The poll thread reads status and registered reads on the robot port: it holds one socket,
    no file-port socket it never uses (the session's own client has the file port)."""
    async with running_sim(SimConfig(motion=False)) as sim:
        async with _client(sim) as client:
            session = ControllerSession("cell", client, interval=0.1, driver="thread")
            before = _sockets()
            task = asyncio.create_task(session.run())
            try:
                await wait_until(lambda: session.reading("status").ok)
                assert len(_sockets() - before) == 1, "the poll thread holds more than its robot port"
                poll_client = session.poller.client
                assert poll_client._robot is not None and poll_client._file is None
                with pytest.raises(RuntimeError, match="robot port only"):
                    poll_client._file_channel()
            finally:
                await _stop(task)
            assert not (_sockets() - before)  # closed with the thread
    assert not _poll_threads()
