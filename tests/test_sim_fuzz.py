"""The simulator never crashes on bad requests and answers them as a controller would (issue 5, short form)."""

from __future__ import annotations

import struct

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hses_tui.protocol import decode_answer
from hses_tui.sim import SimConfig, Simulator

ADDR = ("127.0.0.1", 50000)
SIM = Simulator(SimConfig(motion=False))
FILE_SIM = Simulator(SimConfig(motion=False))
COMMANDS = sorted(SIM._commands) + [0x0000, 0x0090, 0x0310, 0xFFFF]


def frame(division: int, rid: int, command: int, instance: int, attribute: int, service: int, data: bytes,
          ack: int = 0, block: int = 0) -> bytes:
    return struct.pack("<4sHHBBBBI8sHHBBH", b"YERC", 32, len(data), 3, division, ack, rid, block, b"99999999",
                       command, instance, attribute, service, 0) + data


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.binary(max_size=600))
def test_random_bytes_never_crash(data: bytes) -> None:
    for answer in SIM.handle_robot(data, ADDR) + FILE_SIM.handle_file(data, ADDR):
        decode_answer(answer)  # whatever is answered is a well-formed answer


@settings(max_examples=1500, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(COMMANDS), st.integers(0, 0xFFFF), st.integers(0, 255),
       st.sampled_from([0x01, 0x02, 0x0E, 0x10, 0x33, 0x34, 0x00, 0x7F]), st.binary(max_size=479),
       st.integers(0, 255))
def test_well_framed_requests_get_exactly_one_proper_answer(command: int, instance: int, attribute: int,
                                                            service: int, data: bytes, rid: int) -> None:
    answers = SIM.handle_robot(frame(1, rid, command, instance, attribute, service, data), ADDR)
    assert len(answers) == 1
    a = decode_answer(answers[0])
    assert a.request_id == rid and a.service == service | 0x80
    assert a.code != 0xCFFF, "a handler raised instead of answering"
    if a.status:
        assert a.data == b"" and (a.status == 0x1F) == bool(a.added_status)


@settings(max_examples=800, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from([0x09, 0x15, 0x16, 0x32, 0x01]), st.binary(max_size=64), st.integers(0, 1),
       st.integers(0, 0xFFFF_FFFF), st.integers(0, 3))
def test_file_port_never_crashes(service: int, data: bytes, ack: int, block: int, rid: int) -> None:
    for answer in FILE_SIM.handle_file(frame(2, rid, 0, 0, 0, service, data, ack, block), ADDR):
        a = decode_answer(answer)
        assert a.request_id == rid
