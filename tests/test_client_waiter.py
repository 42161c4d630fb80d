"""The hot-path pieces of the client: Waiter (resumes a task from the socket callback), the
channel's single deadline timer, and Gate (max_in_flight without a Semaphore)."""

from __future__ import annotations

import asyncio
import contextvars

import pytest

from hses_tui.client import ClientConfig, HSESClient, Permissions
from hses_tui.client.gate import Gate
from hses_tui.client.link import LinkStats
from hses_tui.client.transport import open_channel
from hses_tui.client.waiter import Waiter
from hses_tui.protocol import VarType
from hses_tui.sim import Faults

from sim_helpers import LOOPBACK, running_sim, wait_until

who = contextvars.ContextVar("who", default="nobody")


async def test_completed_from_a_loop_callback_the_task_resumes_before_the_callback_returns() -> None:
    loop = asyncio.get_running_loop()
    events: list[str] = []
    waiter = Waiter(loop)
    done = loop.create_future()

    async def wait() -> None:
        who.set("the waiting task")
        events.append(f"resumed with {await waiter} as {who.get()}")

    task = asyncio.create_task(wait())
    await asyncio.sleep(0)  # let it reach the await

    def callback() -> None:  # what the socket's reader callback does
        waiter.set_result("answer", now=True)
        events.append("callback returns")
        done.set_result(None)

    loop.call_soon(callback)
    await done
    await task
    assert events == ["resumed with answer as the waiting task", "callback returns"]


async def test_completed_from_inside_a_task_the_waiter_resumes_through_the_loop() -> None:
    loop = asyncio.get_running_loop()
    events: list[str] = []
    waiter = Waiter(loop)

    async def wait() -> None:
        events.append(f"resumed with {await waiter}")

    task = asyncio.create_task(wait())
    await asyncio.sleep(0)
    waiter.set_result("answer", now=True)  # a task is running (this one): no nested resume
    events.append("setter goes on")
    await task
    assert events == ["setter goes on", "resumed with answer"]


async def test_a_cancelled_wait_raises_cancelled_error_and_a_late_result_is_ignored() -> None:
    loop = asyncio.get_running_loop()
    waiter = Waiter(loop)
    task = asyncio.create_task(_await(waiter))
    await asyncio.sleep(0)
    task.cancel("operator left")
    with pytest.raises(asyncio.CancelledError):
        await task
    assert waiter.cancelled()
    waiter.set_result("too late", now=True)
    with pytest.raises(asyncio.CancelledError):
        waiter.result()


async def _await(waiter: Waiter):
    return await waiter


async def test_one_timer_enforces_every_deadline_shorter_ones_first() -> None:
    channel = await open_channel(LOOPBACK, 9, 1, LinkStats())
    loop = asyncio.get_running_loop()
    try:
        order: list[str] = []

        async def wait(name: str, timeout: float) -> None:
            exchange = await channel.open_exchange()
            start = loop.time()
            with pytest.raises(TimeoutError):
                await exchange.receive(timeout)
            assert loop.time() - start >= timeout - 0.002
            order.append(name)
            exchange.close(timed_out=True)

        # The long wait arms the timer first; the short one must not wait for it.
        await asyncio.gather(wait("long", 0.4), wait("short", 0.05))
        assert order == ["short", "long"]
        assert channel._timer is None  # nothing left to watch: no timer left behind
    finally:
        channel.close()


async def test_a_cancelled_request_releases_its_id_and_its_slot() -> None:
    async with running_sim(faults=Faults(robot_port_silent=True)) as sim:
        _, port = sim.robot_address
        _, file_port = sim.file_address
        client = HSESClient(ClientConfig(LOOPBACK, robot_port=port, file_port=file_port, timeout=5.0))
        async with client:
            task = asyncio.create_task(client.read_status())
            await wait_until(lambda: len(client._robot._in_flight) == 1)
            task.cancel()
            with pytest.raises(asyncio.CancelledError):
                await task
            assert client._robot._in_flight == {}
            assert client._slots.take_now()  # the only slot (max_in_flight=1) is free again
            client._slots.give()


async def test_gate_serves_in_order_and_a_cancelled_waiter_passes_its_slot_on() -> None:
    gate = Gate(1)
    assert gate.take_now()
    order: list[str] = []

    async def take(name: str) -> None:
        await gate.take()
        order.append(name)

    first = asyncio.create_task(take("first"))
    second = asyncio.create_task(take("second"))
    third = asyncio.create_task(take("third"))
    await asyncio.sleep(0)
    assert not gate.take_now()  # queued requests come before a newcomer
    first.cancel()
    gate.give()
    await second
    assert order == ["second"] and not third.done()
    gate.give()
    await third
    gate.give()
    assert order == ["second", "third"]
    assert gate.take_now() and not gate.take_now()  # exactly one slot, none lost or made up
    with pytest.raises(asyncio.CancelledError):
        await first


async def test_a_loop_without_reader_callbacks_gets_a_datagram_transport(monkeypatch) -> None:
    """Windows' proactor loop has no add_reader: reads, writes and transfers work all the same."""
    loop = asyncio.get_running_loop()
    async with running_sim() as sim:
        sim.sim.state.files.put("HOME.JBI", b"/JOB\r\n//NAME HOME\r\nNOP\r\nEND\r\n")

        def no_reader_callbacks(*args, **kwargs):
            raise NotImplementedError  # what ProactorEventLoop.add_reader does

        monkeypatch.setattr(loop, "add_reader", no_reader_callbacks)
        _, port = sim.robot_address
        _, file_port = sim.file_address
        client = HSESClient(ClientConfig(LOOPBACK, robot_port=port, file_port=file_port),
                            Permissions(writes=True))
        async with client:
            assert isinstance(client._robot.current._detach.__self__, asyncio.BaseTransport)
            await client.write_variable("B", 7, 42)
            assert await client.read_variable("B", 7) == 42
            assert sim.sim.state.get_variable(VarType.B, 7) == 42
            assert await client.read_file("HOME.JBI") == b"/JOB\r\n//NAME HOME\r\nNOP\r\nEND\r\n"
        assert client.stats.discarded == 0
