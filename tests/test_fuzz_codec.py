"""Fuzzing the codec with hypothesis (issue 5, short form; scripts/fuzz.py runs a million inputs).

Whatever bytes arrive, the decoders raise nothing but ProtocolError (ControllerError for an error
status), and a valid answer survives any single bit flip without an untyped exception.
"""

from __future__ import annotations

import sys
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from reliability.fuzzing import Generator, Report, check_codec, read_operations, seed_answers, seed_requests  # noqa: E402
from hses_tui.protocol import (AnswerPacket, ControllerError, Division, ProtocolError, decode_answer,  # noqa: E402
                               decode_request, parse_file_list)

import random  # noqa: E402

SEEDS = seed_requests() + seed_answers()
OPS = read_operations()
FUZZ = settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@FUZZ
@given(st.binary(max_size=600))
def test_decoders_raise_only_protocol_error(datagram):
    for decode in (decode_answer, decode_request):
        try:
            decode(datagram)
        except ProtocolError:
            pass


@FUZZ
@given(st.sampled_from(SEEDS), st.integers(0, 10**9))
def test_mutated_valid_datagrams_raise_only_typed_errors(seed, n):
    gen = Generator(n, SEEDS)
    report = Report("codec")
    for _ in range(5):
        check_codec(gen.mutate(seed), report, random.Random(n))
    assert report.failures == 0, report.examples


@FUZZ
@given(st.sampled_from(range(len(OPS))), st.binary(max_size=479),
       st.sampled_from([(0, ()), (0x1F, (0xA001,)), (0x08, ()), (0x28, ()), (0x1F, (0xB003, 0x0001))]))
def test_every_read_decoder_on_any_data_part(index, data, error):
    op = OPS[index]
    status, added = error
    try:
        op.result(AnswerPacket(Division.ROBOT, 1, op.service | 0x80, status, added, data))
    except (ProtocolError, ControllerError):
        pass


@FUZZ
@given(st.binary(max_size=479))
def test_file_list_parser_on_any_bytes(data):
    try:
        names = parse_file_list(data, "cp932")
    except ProtocolError:
        return
    assert all(isinstance(n, str) for n in names)


@FUZZ
@given(st.sampled_from([s for s in SEEDS if s[10] == 1]), st.integers(0, 255), st.integers(0, 7))
def test_any_single_bit_flip_of_a_valid_answer_is_typed(answer, position, bit):
    flipped = bytearray(answer)
    pos = position % len(flipped)
    flipped[pos] ^= 1 << bit
    try:
        decoded = decode_answer(bytes(flipped))
    except ProtocolError:
        return
    assert decoded.ack == 1 and decoded.service & 0x80


def test_seeded_random_run_has_no_untyped_exception():
    from reliability.fuzzing import fuzz

    report = fuzz("codec", 20_000, seed=3)
    assert report.inputs == 20_000 and report.typed_errors > 0
    assert report.failures == 0 and report.hangs == 0, report.examples
