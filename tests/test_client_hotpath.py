"""The blocking driver's request path cut for CPU (issue 14, hotpath): what it may share and what
it must still read anew.

- A decoder keeps the frozen values it made by the bytes they came from (``_fast.remember``):
  the same answer gives the same value, any other answer a value decoded from it, the tables
  stay bounded, and on the wire a changed controller reads changed (status, job, alarm slot,
  position, torque), through the blocking driver's plain path.
- One clock reading serves the id's take and the deadline, another the id's release, the
  link's last answer and the round trip: a request reads the clock four times (seven before),
  and the round trip measured is still the controller's (a 20 ms service reads 20 ms or more).
"""

from __future__ import annotations

import asyncio
import struct
import time

import pytest

from hses_tui import protocol as P
from hses_tui.client import ClientConfig
from hses_tui.client import blocking, client as client_module, link, transport
from hses_tui.client.blocking import BlockingClient, run
from hses_tui.protocol import _fast, alarms, axes, job, positions, status
from hses_tui.sim import Faults, SimConfig
from tests.sim_helpers import LOOPBACK, running_sim

ALARM = struct.pack("<III", 1234, 5, 1) + b"2026/12/15 07:30".ljust(16, b"\0") + b"SERVO OFF".ljust(32, b"\0")
CASES = [
    (status.Status.decode, struct.pack("<II", 0x4C, 0x40), struct.pack("<II", 0x4C, 0x41)),
    (lambda d: job.JobInfo.decode(d, "cp932"), b"JOB-A".ljust(32, b"\0") + struct.pack("<III", 3, 1, 10000),
     b"JOB-A".ljust(32, b"\0") + struct.pack("<III", 4, 1, 10000)),
    (lambda d: alarms.Alarm.decode(d, "cp932"), bytes(60), ALARM),
    (positions.Position.decode, struct.pack("<13i", 0, 0, 0, 0, 0, *range(8)),
     struct.pack("<13i", 0, 0, 0, 0, 0, *range(1, 9))),
    (axes.AxisValues.decode, struct.pack("<8i", *range(8)), struct.pack("<8i", *range(-8, 0))),
]


@pytest.mark.parametrize("decode, same, other", CASES)
def test_the_same_answer_gives_the_same_value_and_another_its_own(decode, same, other) -> None:
    first = decode(bytes(same))  # a new bytes object each time, as every answer's data is
    again = decode(bytes(same))
    changed = decode(bytes(other))
    assert again is first  # made once (before: a new object per answer)
    assert changed != first and changed.encode() == other and first.encode() == same
    # A bytearray (not hashable) and a value read from it: decoded, equal, not kept.
    assert decode(bytearray(same)) == first


def test_the_tables_of_values_are_bounded() -> None:
    for n in range(_fast.SEEN_MAX + 50):
        value = status.Status.decode(struct.pack("<II", n, 7))
        assert (value.data1, value.data2) == (n, 7)
        assert len(status._SEEN) <= _fast.SEEN_MAX
    assert status.Status.decode(struct.pack("<II", 3, 7)).data1 == 3  # emptied, made again


def test_a_malformed_answer_is_refused_as_before_and_not_kept() -> None:
    tables = (status._SEEN, job._SEEN, alarms._SEEN, positions._SEEN, axes._SEEN)
    bad = [bytes(same) + b"\0\0\0\0\0" for _, same, _ in CASES]
    for (decode, _, _), data in zip(CASES, bad):
        with pytest.raises(P.ProtocolError):
            decode(data)
    kept = {key if isinstance(key, bytes) else key[0] for table in tables for key in table}
    assert not kept & set(bad)


async def test_a_changed_controller_reads_changed_through_the_blocking_driver() -> None:
    """Each read twice (the second the same answer: the kept value), then the simulator changed
    and each read again: the new values, never the kept ones."""
    async with running_sim(SimConfig(motion=False)) as sim:
        config = ClientConfig(LOOPBACK, robot_port=sim.robot_address[1],
                              file_port=sim.file_address[1], timeout=1.0, max_in_flight=8)
        ops = [P.read_status(), P.read_job(), P.read_alarm(1), P.read_position("R1", False),
               P.read_torque("R1")]
        state = sim.state
        group = state.group_by_instance(1)

        def reads() -> tuple[list, list, list]:
            with BlockingClient(config) as client:
                before = run(client.gather(ops))
                again = [run(client.execute(op)) for op in ops]
                state.set_servo(not state.servo)
                state.tasks[0].line += 5
                state.raise_alarm(4321, "TEST ALARM")
                group.set_pulse([p + 1000 for p in group.pulse])
                group.torque = [t + 7 for t in group.torque]
                return before, again, run(client.gather(ops))

        before, again, after = await asyncio.to_thread(reads)
    assert all(a is b for a, b in zip(before, again))
    st0, job0, alarm0, pos0, torque0 = before
    st1, job1, alarm1, pos1, torque1 = after
    assert st1.servo_on != st0.servo_on and st1.alarm and not st0.alarm
    assert job1.line == job0.line + 5
    assert alarm1.code == 4321 and alarm0.code == 0
    assert pos1.axes[:6] == tuple(a + 1000 for a in pos0.axes[:6])
    assert torque1.values == tuple(t + 7 for t in torque0.values)


def _count_clock_readings(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    calls: list[str] = []
    real_monotonic, real_perf = time.monotonic, time.perf_counter

    def monotonic() -> float:
        calls.append("monotonic")
        return real_monotonic()

    def perf_counter() -> float:
        calls.append("perf_counter")
        return real_perf()

    for module in (blocking, transport, link):
        monkeypatch.setattr(module, "_monotonic", monotonic)
    monkeypatch.setattr(blocking, "_perf_counter", perf_counter)
    monkeypatch.setattr(client_module.time, "perf_counter", perf_counter)
    return calls


async def test_a_request_reads_the_clock_four_times(monkeypatch: pytest.MonkeyPatch) -> None:
    """The id's take and the deadline share a reading, the id's release, the link's last answer
    and (perf_counter being the monotonic clock here) the round trip another; the send and the
    wait have theirs. Seven readings before (bench 1: a reading is about 40 ns of the 4 us)."""
    async with running_sim(SimConfig(motion=False)) as sim:
        config = ClientConfig(LOOPBACK, robot_port=sim.robot_address[1],
                              file_port=sim.file_address[1], timeout=1.0)

        def reads() -> list[int]:
            with BlockingClient(config) as client:
                run(client.read_status())
                calls = _count_clock_readings(monkeypatch)
                counts = []
                for _ in range(20):
                    calls.clear()
                    run(client.read_status())
                    counts.append(len(calls))
                return counts

        counts = await asyncio.to_thread(reads)
    expected = 4 if blocking._SAME_CLOCK else 5
    assert max(counts) == expected, counts  # a wait that times out once would read it again


async def test_the_round_trip_is_still_the_controllers() -> None:
    """One reading for the release and the round trip: the link's RTT is what the controller
    took (a 20 ms service), and its last answer is of the answer's time, not of the send."""
    async with running_sim(SimConfig(motion=False), Faults(service_ms=20.0)) as sim:
        config = ClientConfig(LOOPBACK, robot_port=sim.robot_address[1],
                              file_port=sim.file_address[1], timeout=1.0)

        def reads() -> tuple[float, float, float]:
            with BlockingClient(config) as client:
                for _ in range(3):
                    run(client.read_status())
                after = time.monotonic()
                return client.stats.rtt_last_ms, client.stats.last_ok, after

        rtt_ms, last_ok, after = await asyncio.to_thread(reads)
    assert 20.0 <= rtt_ms < 1000.0
    assert after - 0.015 <= last_ok <= after  # read after the answer came (20 ms after the send)
