"""Network faults through the real client against the simulator on 127.0.0.1 (issue 5, short form).

Every scenario asserts outcomes from the simulator's own state and counters: no read returns a
value the simulator does not hold, no write is applied twice, a write reported "ok" was applied
exactly once, one reported "refused" was not applied. The full matrix: scripts/fault_matrix.py.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from reliability import network  # noqa: E402
from reliability.common import Scale, client_for, simulator  # noqa: E402
from hses_tui.client import OutcomeUnknown  # noqa: E402
from hses_tui.protocol import AnswerPacket, Division, ProtocolError, decode_answer  # noqa: E402
from hses_tui.sim import Faults, SimConfig  # noqa: E402

SCALE = Scale(reads=30, writes=10, app_seconds=0.5)


def assert_safe(figures: dict) -> None:
    assert figures.get("wrong values", 0) == 0, figures
    assert figures.get("writes applied more than once", 0) == 0, figures
    assert figures.get("ok but not applied", 0) == 0, figures
    assert figures.get("said not done, but applied", 0) == 0, figures


@pytest.mark.parametrize("name", ["loss 0 %", "loss 10 %", "loss 30 %", "duplication", "reordering",
                                  "delay spikes", "truncation", "corruption (header)",
                                  "foreign address", "foreign request id"])
async def test_network_fault_keeps_reads_right_and_writes_single(name):
    row = await network.network_row(name, SCALE)
    f = row.figures
    if name == "corruption (header)":
        # A status flipped 0x00 -> 0x08 is a defined refusal ("command not defined"): no client
        # can tell it from a real one. Every other header flip must be caught.
        assert f.get("said not done, but applied", 0) <= f.get("status 0x00->0x08 flips", 0)
        f = dict(f, **{"said not done, but applied": 0})
    assert_safe(f)
    assert f["reads"] == SCALE.reads and f["writes"] == SCALE.writes
    assert row.ok in ((True, "LIMIT") if name == "corruption (header)" else (True,)), row.result
    if name == "loss 0 %":
        assert f["reads completed"] == SCALE.reads and f["writes ok"] == SCALE.writes
    if name == "duplication":
        assert f["discarded duplicate"] > 0
    if name in ("truncation", "corruption (header)"):
        assert f["discarded malformed"] > 0
    if name == "foreign address":
        assert f["discarded foreign"] >= f["forged answers sent"] > 0
    if name == "delay spikes":
        assert f["discarded late"] > 0 and f["outcome unknown reported"] > 0


async def test_loss_60_percent_reports_unknown_writes_but_never_repeats_them():
    row = await network.network_row("loss 60 %", Scale(reads=12, writes=12, app_seconds=0.5), seed=3)
    f = row.figures
    assert_safe(f)
    assert f["outcome unknown reported"] > 0
    assert f.get("reads unreachable", 0) > 0


async def test_data_part_corruption_is_a_protocol_limit_and_is_reported_as_such():
    """HSES has no checksum: a flipped bit inside a value cannot be detected by any client."""
    row = await network.network_row("corruption (data)", SCALE)
    assert row.figures["bits flipped"] > 0
    assert row.figures.get("writes applied more than once", 0) == 0
    assert row.ok == "LIMIT" or (row.ok is True and row.figures.get("wrong values", 0) == 0)


@pytest.mark.parametrize("status,size", [(0x01, 0), (0x02, 0), (0x10, 0), (0x40, 0), (0x80, 0), (0x00, 1), (0x00, 2)])
def test_an_answer_with_an_undefined_status_is_garbled_not_a_refusal(status, size):
    """Regression (found by the matrix): a write answer whose status byte got a bit flipped was
    reported as "refused" although the controller had applied it. §3.1 defines only 0x00, 0x08,
    0x09, 0x28 and 0x1F, and a normal answer carries no added status: anything else is never a
    refusal (issue 9: an undefined status byte is an answer whose outcome is unknown)."""
    from hses_tui.protocol import write_variable, VarType
    good = AnswerPacket(Division.ROBOT, 5, 0x90).encode()
    bad = bytearray(good)
    bad[25] = status
    bad[26] = size
    with pytest.raises(ProtocolError):
        write_variable(VarType.D, 70, 1).result(decode_answer(bytes(bad)))


async def test_write_whose_answer_status_is_flipped_is_outcome_unknown_and_applied_once():
    async with simulator(SimConfig(motion=False), Faults()) as sim:
        original = sim._sendto

        def flip_status(port, answer, addr):
            original(port, answer[:25] + bytes([answer[25] ^ 0x01]) + answer[26:], addr)

        sim._sendto = flip_status
        async with client_for(sim, writes=True) as client:
            with pytest.raises(OutcomeUnknown):
                await client.write_variable("D", 70, 123456)
        assert [w for w in sim.counters.writes if w[1] == 123456] == [("D070", 123456)]
