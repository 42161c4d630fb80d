"""Under loss, duplication and reordering: reads return only correct values, writes apply at most once.

The simulator's faults are seeded, so every run sees the same sequence of losses.
"""

from __future__ import annotations

import contextlib
import random
from collections import Counter

import pytest
from sim_helpers import running_sim

from hses_tui import protocol as P
from hses_tui.client import ClientConfig, HSESClient, OutcomeUnknown, Permissions, Unreachable
from hses_tui.protocol import VarType
from hses_tui.sim import Faults, SimConfig


@contextlib.asynccontextmanager
async def connected(faults: Faults, **client_kw):
    async with running_sim(SimConfig(motion=False), faults) as sim:
        host, port = sim.robot_address
        _, file_port = sim.file_address
        kw = {"timeout": 0.03, "retries": 6, "retry_delay": 0.0, "max_in_flight": 16, **client_kw}
        client = HSESClient(ClientConfig(host, robot_port=port, file_port=file_port, **kw),
                            Permissions(writes=True))
        async with client:
            yield sim, client


@pytest.mark.parametrize("seed", [11])
async def test_thousands_of_reads_return_only_correct_values(seed: int) -> None:
    faults = Faults(loss=0.25, duplicate=0.2, reorder=0.2, jitter_ms=40, stray=0.1, truncate=0.02,
                    seed=seed)
    async with connected(faults) as (sim, client):
        rng = random.Random(seed)
        for i in range(100):  # distinct values, so a misrouted answer would show
            sim.state.b[i] = (i * 7 + 3) % 256
            sim.state.d[i] = 1_000_003 * i - 50_000_000
            sim.state.i[i] = i * 300 - 15_000
        ops, expected = [], []
        for _ in range(2000):
            var = rng.choice((VarType.B, VarType.D, VarType.I))
            index = rng.randrange(100)
            ops.append(P.read_variable(var, index))
            expected.append(sim.state.get_variable(var.name, index))
        results = await _gather_tolerant(client, ops)
        completed = [(r, e) for r, e in zip(results, expected) if not isinstance(r, Unreachable)]
        wrong = [(r, e) for r, e in completed if r != e]
        assert wrong == []
        assert len(completed) >= 1900  # retries rescue nearly every read
        stats = client.stats
        assert stats.retries > 100 and stats.discarded_duplicate > 0 and stats.discarded_late > 0
        assert stats.discarded_malformed > 0  # the truncated ones


async def test_plural_reads_under_faults_are_exact() -> None:
    faults = Faults(loss=0.2, duplicate=0.2, reorder=0.2, seed=5)
    async with connected(faults) as (sim, client):
        for i in range(100):
            sim.state.d[i] = i * i - 3
        for _ in range(50):
            try:
                values = await client.read_range("D", 0, 100)
            except Unreachable:
                continue
            assert values == [i * i - 3 for i in range(100)]


async def test_every_write_is_applied_at_most_once() -> None:
    faults = Faults(loss=0.25, duplicate=0.2, reorder=0.2, seed=3)
    async with connected(faults) as (sim, client):
        outcomes: Counter[str] = Counter()
        confirmed: list[tuple[str, int]] = []
        for n in range(200):
            index, value = n % 100, 10_000 + n  # every value written only once
            try:
                await client.write_variable("D", index, value)
            except OutcomeUnknown:
                outcomes["unknown"] += 1
                continue
            outcomes["ok"] += 1
            confirmed.append((str(P.Address(VarType.D, index)), value))
        applied = Counter(sim.counters.writes)
        assert max(applied.values()) == 1  # never twice
        for write in confirmed:  # a confirmed write really happened
            assert applied[write] == 1
        assert outcomes["unknown"] > 0 and outcomes["ok"] > 0
        assert client.stats.retries == 0  # writes are never resent


async def _gather_tolerant(client: HSESClient, ops) -> list:
    import asyncio

    async def one(op):
        try:
            return await client.execute(op)
        except Unreachable as exc:
            return exc

    return list(await asyncio.gather(*(one(op) for op in ops)))


async def test_lost_answers_make_writes_unknown_but_applied_once() -> None:
    # Every request arrives, every answer is lost: each write ran exactly once and each one
    # reports "outcome unknown"; none is resent.
    async with connected(Faults(request_loss=0.0, answer_loss=1.0)) as (sim, client):
        for n in range(20):
            with pytest.raises(OutcomeUnknown):
                await client.write_variable("I", n, n - 10)
        assert sim.counters.writes == [(str(P.Address(VarType.I, n)), n - 10) for n in range(20)]
        assert sim.state.i[:20] == [n - 10 for n in range(20)]
        assert client.stats.sent == 20 and client.stats.retries == 0
