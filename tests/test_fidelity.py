"""Issue 9 item 3 (fidelity): real UDP against the simulator on 127.0.0.1.

Each test names the behaviour the corrected PROTOCOL.md (§2, §4.2, §5.20, §8) asks for and
asserts it on the simulator's state, its counters or the values the client returns.
"""

from __future__ import annotations

import pytest

from hses_tui import protocol as P
from hses_tui.client import ClientConfig, HSESClient, OutcomeUnknown, Permissions, Unreachable
from hses_tui.sim import SimConfig

from sim_helpers import running_sim


def client_of(sim, writes: bool = False, **overrides) -> HSESClient:
    host, port = sim.robot_address
    values = dict(timeout=0.3, file_timeout=0.5, retries=1, retry_delay=0.0)
    values.update(overrides)
    return HSESClient(ClientConfig(host, port, sim.file_address[1], **values),
                      Permissions(writes=writes, control=writes))


def status_byte(sim, status: int) -> None:
    """Every robot-port answer leaves with ``status`` in byte 25 (a controller of another
    firmware, or a damaged datagram); the request is executed as usual."""
    original = sim._sendto

    def send(port, answer, addr):
        if port.division == P.Division.ROBOT:
            answer = answer[:25] + bytes([status]) + answer[26:]
        original(port, answer, addr)

    sim._sendto = send


# -- unknown status byte: an answer, not silence ---------------------------------------------------

async def test_a_write_answered_with_an_unknown_status_is_outcome_unknown_not_no_answer():
    async with running_sim(SimConfig(motion=False)) as sim:
        status_byte(sim, 0x42)
        async with client_of(sim, writes=True) as client:
            with pytest.raises(OutcomeUnknown) as caught:
                await client.write_variable("D", 70, 123456)
            assert "answered with unknown status 0x42: outcome unknown" in str(caught.value)
            assert "no answer" not in str(caught.value)
            assert client.stats.timeouts == 0  # it was heard, not waited out
    assert [w for w in sim.counters.writes if w[1] == 123456] == [("D070", 123456)]  # sent once


async def test_a_read_answered_with_an_unknown_status_is_a_protocol_error_naming_the_byte():
    async with running_sim(SimConfig(motion=False)) as sim:
        status_byte(sim, 0x42)
        async with client_of(sim) as client:
            with pytest.raises(P.ProtocolError) as caught:
                await client.read_variable("D", 1)
            assert not isinstance(caught.value, (Unreachable, P.ControllerError))
            assert "unknown status 0x42" in str(caught.value)
            assert client.stats.timeouts == 0
