"""Request-id and local-port rules of the transport (issue 9 item 1, PROTOCOL.md §10).

``IdBook`` is pure bookkeeping (the clock is passed in); the channel is checked on real loopback
sockets."""

from __future__ import annotations

import time

import pytest

from hses_tui import protocol as P
from hses_tui.client.ids import DUPLICATE, FOREIGN, LATE, IdBook
from hses_tui.client.link import LinkStats
from hses_tui.client.transport import LAST_ID, open_channel


def test_ids_go_out_least_recently_used_first_and_only_after_the_hold() -> None:
    book = IdBook(hold=10.0)
    taken = [book.take(0.0) for _ in range(LAST_ID)]
    assert taken == list(range(1, LAST_ID + 1))
    assert book.take(0.0) is None  # all 255 in flight
    for rid in (7, 3, 200):
        book.give_back(rid, now=1.0)
    assert book.take(10.9) is None  # 7 was released 9.9 s ago: too fresh
    assert book.ready_at() == 11.0
    assert [book.take(11.0), book.take(11.0), book.take(11.0)] == [7, 3, 200]


def test_an_id_is_held_whatever_ended_its_exchange_and_answers_to_it_are_classified() -> None:
    book = IdBook(hold=5.0)
    answered, timed_out = book.take(0.0), book.take(0.0)
    book.give_back(answered, 1.0)
    book.give_back(timed_out, 1.0, timed_out=True)
    assert book.classify(answered) == DUPLICATE and book.classify(timed_out) == LATE
    assert book.classify(99) == FOREIGN and book.classify(0) == FOREIGN
    # only 253 never-used ids come out before the two held ones age
    got = {book.take(2.0) for _ in range(253)}
    assert answered not in got and timed_out not in got and book.take(5.9) is None
    assert book.take(6.0) == answered


@pytest.fixture
async def channel():
    channel = await open_channel("127.0.0.1", 9, 1, LinkStats(), hold=0.2, max_ports=3)
    yield channel
    channel.close()


async def test_no_port_and_id_pair_is_reused_within_the_hold(channel) -> None:
    released: dict[tuple, float] = {}
    pairs = 0
    for _ in range(1200):  # 3 ports x 255 ids per 0.2 s: the pool runs short and waits
        exchange = await channel.open_exchange()
        key = (exchange.channel.sockname, exchange.request_id)
        now = time.monotonic()
        if key in released:
            assert now - released[key] >= channel.hold
            pairs += 1
        exchange.close()
        released[key] = time.monotonic()
    assert pairs > 0 and len({k[0] for k in released}) == 3 == len(channel.ports)


async def test_ports_are_added_when_ids_run_short_and_closed_when_idle() -> None:
    channel = await open_channel("127.0.0.1", 9, 1, LinkStats(), hold=0.15, max_ports=8)
    try:
        for _ in range(4 * LAST_ID):  # a burst: four ports' worth of ids within the hold
            channel.try_open_exchange().close()
        assert len(channel.ports) == 4
        # Traffic slows to a trickle (one request at a time, each waiting out a short deadline):
        # ports idle for a whole hold are closed, the current one stays.
        deadline = time.monotonic() + 10
        while len(channel.ports) > 1 and time.monotonic() < deadline:
            exchange = await channel.open_exchange()
            with pytest.raises(TimeoutError):
                await exchange.receive(0.02)
            exchange.close(timed_out=True)
        assert len(channel.ports) == 1
    finally:
        channel.close()


async def test_answer_for_a_closed_id_is_counted_not_delivered(channel) -> None:
    late = await channel.open_exchange(0x0E)
    late.close(timed_out=True)
    done = await channel.open_exchange(0x0E)
    done.close()
    live = await channel.open_exchange(0x0E)
    remote = channel.remote
    channel.datagram_received(P.AnswerPacket(1, late.request_id, 0x8E).encode(), remote)
    channel.datagram_received(P.AnswerPacket(1, done.request_id, 0x8E).encode(), remote)
    channel.datagram_received(P.AnswerPacket(1, live.request_id, 0x81).encode(), remote)  # wrong service
    stats = channel.stats
    assert (stats.discarded_late, stats.discarded_duplicate, stats.discarded_foreign) == (1, 1, 1)
    channel.datagram_received(P.AnswerPacket(1, live.request_id, 0x8E, data=b"\x07").encode(), remote)
    assert (await live.receive(1.0)).data == b"\x07"
    live.close()


async def test_an_answer_on_another_port_never_reaches_an_exchange_with_the_same_id() -> None:
    channel = await open_channel("127.0.0.1", 9, 1, LinkStats(), hold=60.0, max_ports=2)
    try:
        first = [channel.try_open_exchange(0x0E) for _ in range(LAST_ID)]
        for exchange in first:
            exchange.close()
        second = channel.try_open_exchange(0x0E)  # id 1 again, but on the second port
        assert second.request_id == first[0].request_id
        assert second.channel is not first[0].channel
        first[0].channel.datagram_received(
            P.AnswerPacket(1, second.request_id, 0x8E, data=b"\x01").encode(), channel.remote)
        assert channel.stats.discarded_duplicate == 1
        with pytest.raises(TimeoutError):
            await second.receive(0.05)
        second.close()
    finally:
        channel.close()
