"""Fuzzing the simulator's request handlers (issue 5, short form; scripts/fuzz.py: a million).

The simulator never raises, never falls back to its catch-all "other error" answer, and answers
every malformed or unknown request as a controller would: a valid answer with the request's id
and service | 0x80, a §3.1 status, no data part on an error, nothing for a runt datagram.
"""

from __future__ import annotations

import logging
import sys
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from reliability.fuzzing import (COMMANDS, SERVICES, Report, _Fallback, check_answers, fuzz,  # noqa: E402
                                       seed_requests)
from hses_tui.protocol import Division, RequestPacket, decode_answer  # noqa: E402
from hses_tui.sim import SimConfig, Simulator  # noqa: E402

FUZZ = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                        HealthCheck.function_scoped_fixture])


def run(sim: Simulator, datagram: bytes, division: int) -> Report:
    report = Report("sim")
    fallback = _Fallback()
    log = logging.getLogger("hses_tui.sim")
    log.addHandler(fallback)
    try:
        handler = sim.handle_file if division == Division.FILE else sim.handle_robot
        answers = handler(datagram, ("127.0.0.1", 40001))
    finally:
        log.removeHandler(fallback)
    if fallback.records:
        report.fail(datagram, "simulator fallback: " + fallback.records[-1][-300:])
    check_answers(datagram, answers, division, report)
    return report


SIM = Simulator(SimConfig(motion=False))


@FUZZ
@given(st.sampled_from(COMMANDS + [0, 0x1234, 0xFFFF]), st.integers(0, 65535), st.integers(0, 255),
       st.sampled_from(SERVICES + [0x00, 0x7F, 0xFF]), st.binary(max_size=479), st.integers(0, 255))
def test_well_framed_requests_are_answered_as_a_controller_would(command, instance, attribute, service, data, rid):
    datagram = RequestPacket(Division.ROBOT, rid, command, instance, attribute, service, data).encode()
    report = run(SIM, datagram, Division.ROBOT)
    assert report.failures == 0, report.examples
    assert report.answers == 1  # a well-framed request always gets exactly one answer


@FUZZ
@given(st.binary(max_size=600), st.sampled_from([Division.ROBOT, Division.FILE]))
def test_any_bytes_never_crash_the_simulator(datagram, division):
    report = run(SIM, datagram, division)
    assert report.failures == 0, report.examples


@FUZZ
@given(st.sampled_from(seed_requests()), st.integers(0, 600), st.binary(min_size=1, max_size=8))
def test_damaged_valid_requests(seed, position, junk):
    pos = position % (len(seed) + 1)
    datagram = seed[:pos] + junk + seed[pos + len(junk):]
    division = Division.FILE if len(seed) > 9 and seed[9] == 2 else Division.ROBOT
    report = run(SIM, datagram, division)
    assert report.failures == 0, report.examples


def test_a_runt_datagram_gets_no_answer_and_a_bad_header_a_typed_error():
    sim = Simulator(SimConfig(motion=False))
    assert sim.handle_robot(b"YERC" + b"\x00" * 20) == []
    bad_size = bytearray(RequestPacket(Division.ROBOT, 7, 0x72, 1, 0, 0x01).encode())
    bad_size[4] = 0x21  # header size 33
    (answer,) = sim.handle_robot(bytes(bad_size))
    decoded = decode_answer(answer)
    assert decoded.request_id == 7 and decoded.status == 0x1F and decoded.added_status[0] == 0xE4A5


def test_seeded_random_run_over_four_controller_configs():
    report = fuzz("sim", 30_000, seed=5)
    assert report.inputs == 30_000 and report.answers > 0
    assert report.failures == 0 and report.hangs == 0, report.examples
