"""Request-id allocation rules of the transport, checked on a real (loopback) channel."""

from __future__ import annotations

import time

import pytest

from hses_tui.client.link import LinkStats
from hses_tui.client.transport import LAST_ID, QUARANTINE_MAX, open_channel


@pytest.fixture
async def channel():
    channel = await open_channel("127.0.0.1", 9, 1, LinkStats(), reuse_age=0.05)
    yield channel
    channel.close()


async def test_ids_run_1_to_255_and_skip_those_in_flight(channel) -> None:
    held = [await channel.open_exchange() for _ in range(10)]
    assert [e.request_id for e in held] == list(range(1, 11))
    for exchange in held[1:]:
        exchange.close()
    # 2..10 are fresh, 1 is in flight: the next ids continue at 11, and after 255 comes 1's
    # successor, never 1 itself while it is held.
    ids = []
    for _ in range(300):
        exchange = await channel.open_exchange()
        ids.append(exchange.request_id)
        exchange.close()
    assert 1 not in ids and 0 not in ids and max(ids) == LAST_ID
    held[0].close()


async def test_an_answered_id_is_not_reused_within_reuse_age(channel) -> None:
    released: dict[int, float] = {}
    for _ in range(600):
        exchange = await channel.open_exchange()
        now = time.monotonic()
        if exchange.request_id in released:
            assert now - released[exchange.request_id] >= channel.reuse_age
        exchange.close()
        released[exchange.request_id] = time.monotonic()


async def test_timed_out_ids_are_quarantined_but_never_all_of_them(channel) -> None:
    for _ in range(200):
        exchange = await channel.open_exchange()
        exchange.close(timed_out=True)
    assert len(channel._quarantine) == QUARANTINE_MAX
    quarantined = set(channel._quarantine)
    exchange = await channel.open_exchange()
    assert exchange.request_id not in quarantined
    exchange.close()


async def test_answer_for_a_closed_id_is_counted_not_delivered(channel) -> None:
    from hses_tui import protocol as P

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
