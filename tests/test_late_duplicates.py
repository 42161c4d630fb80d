"""Late duplicate answers (issue 9 item 1): a copy of an earlier answer, delivered 0.1-2 s late,
never becomes the answer to a later request, on the robot port and on the file port.

30 % of answers are repeated late, by the simulator's own fault (``Faults.late_duplicate``) and,
so the proof does not rest on our own fault code, by an independent proxy in front of it
(reliability/proxy.py). Every value read is compared with the simulator's state; every address
holds a different value, so an answer taken for the wrong request shows. The full-sized form
(100,000 reads, copies up to 10 s late) is in the fault matrix (reliability/late.py).
"""

from __future__ import annotations

import random
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from reliability import late  # noqa: E402
from hses_tui.protocol import read_variable, VarType  # noqa: E402

DELAY_MS = (100.0, 2000.0)
# A controller takes ~10 ms per request; 0.5 ms keeps the test short while a request still
# spends most of its time waiting for its answer, where a copy can meet it.
SERVICE_MS = 0.5


def discarded(stats) -> int:
    return stats.discarded_duplicate + stats.discarded_late + stats.discarded_foreign


@pytest.mark.parametrize("proxy", [False, True], ids=["sim fault", "independent proxy"])
async def test_reads_of_every_type_never_take_a_late_copy(proxy: bool) -> None:
    """Single and plural reads of B, I, D, R, S, P, BP, EX, M and IO, four readers at once."""
    async with late.late_setup(0.30, DELAY_MS, seed=11, proxy=proxy, service_ms=SERVICE_MS,
                               max_in_flight=4) as (sim, client, source):
        truth = await late.baseline(sim, client)
        f = await late.read_many(sim, client, truth, reads=3000, seed=3, source=source, parallel=4)
        copies = late.copies_sent(source)
        stats = client.stats
    assert f["wrong values"] == 0, f
    assert f["reads completed"] == f["reads"] >= 3000 and f["state changed"] == 0, f
    assert f["copies still pending"] == 0, f
    # The copies did reach the client and were thrown away (not merely never sent).
    assert copies > 600 and discarded(stats) >= 0.9 * copies, (copies, stats)


@pytest.mark.parametrize("proxy", [False, True], ids=["sim fault", "independent proxy"])
async def test_a_burst_of_single_reads_never_takes_a_late_copy(proxy: bool) -> None:
    """Eight reads in flight at once: eight ids open at every moment for a copy to hit."""
    async with late.late_setup(0.30, DELAY_MS, seed=5, proxy=proxy, service_ms=SERVICE_MS,
                               max_in_flight=8) as (sim, client, source):
        truth = await late.baseline(sim, client)
        rng = random.Random(1)
        keys = [k for k in truth if k[0] in ("B", "I", "D", "R", "M")]
        wrong = rounds = 0
        while rounds < 20 or late.copies_pending(source):
            rounds += 1
            if rounds == 20:
                late.stop_copying(source)  # then read on until every copy has arrived
            assert rounds < 1000, "copies never all sent"
            batch = [rng.choice(keys) for _ in range(240)]
            got = await client.gather(read_variable(VarType[var], index) for var, index in batch)
            wrong += sum(value != truth[key] for value, key in zip(got, batch))
        copies, stats = late.copies_sent(source), client.stats
    assert wrong == 0
    assert copies > 600 and discarded(stats) >= 0.9 * copies, (copies, stats)


@pytest.mark.parametrize("proxy", [False, True], ids=["sim fault", "independent proxy"])
async def test_file_transfers_never_take_a_late_copy(proxy: bool) -> None:
    async with late.late_setup(0.30, DELAY_MS, seed=2, proxy=proxy, service_ms=SERVICE_MS) as (sim, client, source):
        contents = late.put_files(sim, 60)
        f = await late.read_files(client, contents, transfers=3000, seed=4, source=source)
        copies = late.copies_sent(source)
        stats = client.stats
    assert f.get("wrong files", 0) == 0 and f.get("wrong lists", 0) == 0, f
    assert f["downloads"] + f["lists"] == f["transfers"] >= 3000, f
    assert f["copies still pending"] == 0, f
    assert copies > 600 and discarded(stats) >= 0.9 * copies, (copies, stats)
