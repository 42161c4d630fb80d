"""The fast paths of issue 14 agree with the slow ones they stand for.

- ``decode_answer`` compares every header field at once and gives the precise message only when
  one fails (``framing._check_answer``, the checks in a controller's order): for any datagram
  both accept the same ones, with the same fields, and refuse the others with the same message.
- ``Operation.result`` takes an answer in one test and says why it refuses it in ``_refuse``:
  the same agreement for any division, service, status and added status.
- The blocking driver's plain-function path (``BlockingClient.execute`` as a ``_Call``) and the
  client's coroutine (``HSESClient.execute``, what the driver runs in a poll thread's bursts)
  give the same outcomes and the same link counters for the same requests on the same seeded
  faults (real UDP against the simulator): one set of rules, two ways of waiting.
"""

from __future__ import annotations

import asyncio
import socket
import struct
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from hses_tui import protocol as P  # noqa: E402
from hses_tui.client import ClientConfig, HSESClient, Permissions  # noqa: E402
from hses_tui.client.blocking import BlockingClient, run  # noqa: E402
from hses_tui.protocol.framing import _ANSWER, _check_answer, decode_answer  # noqa: E402
from hses_tui.sim import Faults, SimConfig  # noqa: E402
from reliability.late import seed_all  # noqa: E402
from tests.sim_helpers import LOOPBACK, running_sim, wait_until  # noqa: E402


def _slow_decode(datagram: bytes) -> P.AnswerPacket:
    """decode_answer as the checks in order, one by one, then the fields of the full layout."""
    if len(datagram) < 32:
        raise P.ProtocolError("short")
    (ident, header_size, data_size, _r1, division, ack, request_id, block, _r2, service, status,
     size, _pad, word1, word2) = _ANSWER.unpack_from(datagram)
    _check_answer(datagram, ident, header_size, data_size, division, ack, service, status, size)
    added = (word1, word2)[:size]
    return P.AnswerPacket(division, request_id, service, status, added, datagram[32:], block, ack)


def _outcome(call, *args):
    try:
        return ("ok", call(*args))
    except P.ProtocolError as error:
        return ("refused", str(error))


# A valid answer's header fields, each replaced now and then by any value of its width.
def _field(valid, width: int):
    return st.one_of(st.just(valid), st.integers(0, (1 << (8 * width)) - 1))


@st.composite
def answers(draw) -> bytes:
    data = draw(st.binary(max_size=40))
    ident = draw(st.sampled_from([b"YERC", b"YERD", b"\0\0\0\0"]))
    fields = (ident, draw(_field(32, 2)), draw(_field(len(data), 2)), draw(_field(3, 1)),
              draw(_field(1, 1)), draw(_field(1, 1)), draw(_field(7, 1)), draw(_field(0x8000_0000, 4)),
              b"99999999", draw(_field(0x81, 1)), draw(st.sampled_from([0, 0x08, 0x1F, 0x42])),
              draw(st.integers(0, 4)), 0, draw(_field(0, 2)), draw(_field(0, 2)))
    return _ANSWER.pack(*fields) + data


@settings(max_examples=3000, deadline=None)
@given(answers())
def test_the_answer_header_in_one_comparison_agrees_with_the_checks_in_order(datagram: bytes) -> None:
    fast, slow = _outcome(decode_answer, datagram), _outcome(_slow_decode, datagram)
    assert fast == slow
    if fast[0] == "ok":
        assert type(fast[1]) is P.AnswerPacket and fast[1].data == datagram[32:]


def test_the_answers_own_layout_still_refuses_each_field_with_its_message() -> None:
    good = P.AnswerPacket(P.Division.ROBOT, 7, 0x81, data=bytes(8)).encode()
    for offset, value, words in ((0, 0x58, "identifier"), (4, 33, "header size"), (9, 3, "division"),
                                 (10, 0, "ACK"), (24, 0x01, "lacks bit 7"), (26, 1, "added status")):
        bad = bytearray(good)
        bad[offset] = value
        with pytest.raises(P.ProtocolError, match=words):
            decode_answer(bytes(bad))
    assert decode_answer(good) == P.AnswerPacket(P.Division.ROBOT, 7, 0x81, data=bytes(8))


OPS = [P.read_status(), P.read_plural(P.VarType.B, 0, 10), P.read_variable(P.VarType.D, 3),
       P.alarm_reset(), P.write_variable(P.VarType.B, 1, 9)]


def _slow_result(op: P.Operation, answer: P.AnswerPacket):
    """Operation.result as it was: every check in order, then the decoder."""
    if answer.division != 1:
        raise P.ProtocolError("answer from the file-control division to a robot-control request")
    if answer.service != (op.service | 0x80):
        raise P.ProtocolError(f"answer service 0x{answer.service:02X} does not match request "
                              f"service 0x{op.service:02X}")
    if answer.status != 0:
        if answer.status not in P.framing.ANSWER_STATUSES:
            outcome = "" if op.kind is P.Kind.READ else ": outcome unknown"
            raise P.UnknownStatus(f"{op.label}: answered with unknown status 0x{answer.status:02X}"
                                  f"{outcome} (PROTOCOL.md §3.1 does not define it)", answer.status)
        raise P.ControllerError(answer.status, answer.added_status, op.label)
    try:
        return op.decode(answer.data)
    except P.ProtocolError as exc:
        raise P.ProtocolError(f"{op.label}: {exc}", exc.code) from None


def _result_outcome(call, op, answer):
    try:
        return ("ok", call(op, answer))
    except P.ControllerError as refused:
        return ("controller", refused.status, refused.added_status, str(refused))
    except P.ProtocolError as error:
        return (type(error).__name__, str(error))


@settings(max_examples=2000, deadline=None)
@given(st.sampled_from(OPS), st.sampled_from([1, 2]), st.integers(0, 255),
       st.sampled_from([0, 0x08, 0x09, 0x1F, 0x28, 0x42]),
       st.lists(st.integers(0, 0xFFFF), max_size=2).map(tuple), st.binary(max_size=48))
def test_the_result_in_one_test_agrees_with_the_checks_in_order(op, division, service, status,
                                                                added, data) -> None:
    if status == 0:
        added = ()
    if service == 0:  # now and then the right service, so that the decoders run too
        service = op.service | 0x80
    answer = P.AnswerPacket(division, 7, service, status, added, data)
    assert _result_outcome(P.Operation.result, op, answer) == _result_outcome(_slow_result, op, answer)


# -- the blocking driver: the plain-function path and the coroutine on the same faults ---------

def _requests(client: BlockingClient, coroutine: bool) -> list:
    """The same mixed requests, each made through ``execute`` (plain path) or through the
    client's coroutine (``HSESClient.execute``), one at a time; each outcome recorded."""
    ops = ([P.read_status()] + [P.read_variable(P.VarType[v], i) for v in ("B", "D", "R", "I")
                                for i in range(0, 30, 3)]
           + [P.read_plural(P.VarType.D, 10, 20), P.write_variable(P.VarType.B, 5, 77),
              P.read_plural(P.VarType.B, 0, 40), P.write_variable(P.VarType.D, 6, -5), P.alarm_reset()]
           + [P.read_variable(P.VarType.M, i) for i in range(12)])
    outcomes = []
    for op in ops:
        try:
            value = run(HSESClient.execute(client, op) if coroutine else client.execute(op))
            outcomes.append(("ok", value))
        except Exception as error:  # every error of a request is an outcome to compare
            outcomes.append((type(error).__name__, str(error).replace(client.address, "HOST")))
    client.drain()  # what is left in the sockets is counted (duplicates answered last)
    return outcomes


async def _one_driver(coroutine: bool) -> tuple[list, dict]:
    faults = Faults(loss=0.08, duplicate=0.1, corrupt=0.05, truncate=0.05, stray=0.05,
                    error_everything=0.05, seed=21)
    async with running_sim(SimConfig(motion=False), faults) as sim:
        seed_all(sim)
        config = ClientConfig(LOOPBACK, robot_port=sim.robot_address[1],
                              file_port=sim.file_address[1], timeout=0.25, retries=3,
                              retry_delay=0.0)  # a lost datagram waits it out: ~16 times a run
        with BlockingClient(config, Permissions(writes=True, control=True)) as client:
            if coroutine:
                client._robot.bursts += 1  # what a poll thread does: execute is the coroutine
            outcomes = await asyncio.to_thread(_requests, client, coroutine)
            stats = client.stats.as_dict()
    for key in ("rtt_last_ms", "rtt_avg_ms", "last_ok"):
        stats.pop(key)
    return outcomes, stats


async def test_the_blocking_plain_path_and_the_coroutine_agree_on_the_same_faults() -> None:
    # Side by side, each on its own simulator and thread (the faults are seeded per simulator):
    # the lost datagrams' timeouts are waited out once, not twice (issue 14: the suite).
    (plain, plain_stats), (coroutine, coroutine_stats) = await asyncio.gather(
        _one_driver(coroutine=False), _one_driver(coroutine=True))
    assert plain == coroutine
    assert plain_stats == coroutine_stats
    kinds = {outcome[0] for outcome in plain}
    # The faults were felt: refusals, unknown outcomes or garbled answers, and retries.
    assert "ok" in kinds and len(kinds) > 1, kinds
    assert plain_stats["retries"] > 0 and plain_stats["discarded_malformed"] > 0, plain_stats


async def _misfit_first(sim, client: BlockingClient, call, misfit_service: int,
                        misfit_data: bytes):
    """Run ``call`` on a thread; while it waits (the simulator answers 150 ms late), send it an
    answer with its id and service that does not fit; the call's outcome."""
    job = asyncio.ensure_future(asyncio.to_thread(call))
    await wait_until(lambda: client._robot._in_flight, message="no request in flight")
    (rid,) = client._robot._in_flight
    misfit = P.AnswerPacket(P.Division.ROBOT, rid, misfit_service, data=misfit_data)
    sim.robot.transport.sendto(misfit.encode(), client._robot.sockname[:2])
    return await job


async def test_the_plain_path_does_not_take_an_answer_that_does_not_fit() -> None:
    async with running_sim(SimConfig(motion=False), Faults(delay_ms=150)) as sim:
        for i in range(6):
            sim.state.b[i] = 10 + i
        config = ClientConfig(LOOPBACK, robot_port=sim.robot_address[1],
                              file_port=sim.file_address[1], timeout=1.0, retries=2)
        with BlockingClient(config, Permissions(writes=True)) as client:
            # A copy of another plural B read's answer (4 values) with this request's id.
            got = await _misfit_first(sim, client, lambda: run(client.read_range("B", 0, 6)),
                                      0xB3, struct.pack("<I", 4) + bytes([99] * 4))
            assert got == [10, 11, 12, 13, 14, 15]
            assert client.stats.discarded_late == 1 and client.stats.retries == 0
            # A write: the misfit is not its confirmation, and not 'outcome unknown' either.
            await _misfit_first(sim, client, lambda: run(client.write_range("D", 10, [5, 6, 7])),
                                0xB4, b"\x03\x00\x00\x00\x00\x00\x00\x00")
            assert sim.state.d[10:13] == [5, 6, 7]
            assert [w for w in sim.counters.writes if w[0] == "D010"] == [("D010", 5)]
            assert client.stats.discarded_late == 2


async def test_a_read_asked_again_is_read_again_with_the_operation_of_its_arguments() -> None:
    """The client keeps the Operation of a repeated read (client._reads), never its value: a
    changed variable reads changed, and an S variable read after the width is known (0x8C, 32
    bytes) is not the 16-byte read kept from before."""
    async with running_sim(SimConfig(motion=False)) as sim:
        seed_all(sim)
        config = ClientConfig(LOOPBACK, robot_port=sim.robot_address[1],
                              file_port=sim.file_address[1], timeout=1.0)
        with BlockingClient(config) as client:
            def reads() -> list:
                got = [run(client.read_range("B", 0, 10)), run(client.read_variable("D", 4))]
                sim.state.set_variable("B", 3, 201)
                sim.state.set_variable("D", 4, -77)
                got += [run(client.read_range("B", 0, 10)), run(client.read_variable("D", 4))]
                short = run(client.read_variable("S", 2))
                client._s_width = 32  # what probe_s_width finds on a controller with 0x8C
                return got + [short, run(client.read_variable("S", 2)), client.stats.as_dict()]
            first_b, first_d, then_b, then_d, s16, s32, stats = await asyncio.to_thread(reads)
    assert first_b[3] != 201 and then_b[3] == 201 and first_d != -77 and then_d == -77
    assert then_b[:3] + then_b[4:] == first_b[:3] + first_b[4:]
    assert sim.counters.executed[(0x8C, 0x0E)] == 1 and sim.counters.executed[(0x7E, 0x0E)] == 1
    assert s16.raw == s32.raw == b"S002-074", (s16, s32)  # the same text, read both ways
    assert stats["sent"] == 6 and stats["answered"] == 6


class _Stop(Exception):
    pass


async def test_a_blocked_wait_ends_at_its_channels_interrupt_and_releases_its_id() -> None:
    """What a poll thread needs to use the plain path: a read waiting on a silent controller
    ends when the channel's ``interrupt`` raises, woken by one datagram to its port, long
    before its timeout; nothing is resent, the id is released, the client stays usable."""
    async with running_sim(SimConfig(motion=False), Faults(robot_port_silent=True)) as sim:
        config = ClientConfig(LOOPBACK, robot_port=sim.robot_address[1],
                              file_port=sim.file_address[1], timeout=30.0, retries=3)
        with BlockingClient(config) as client:
            stopping = []

            def interrupt() -> None:
                if stopping:
                    raise _Stop()

            client._robot.interrupt = interrupt
            job = asyncio.ensure_future(asyncio.to_thread(run, client.read_status()))
            await wait_until(lambda: client._robot._in_flight, message="no request in flight")
            stopping.append(True)
            with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as poke:
                poke.sendto(b"", client._robot.sockname[:2])  # (asyncio would not send it empty)
                with pytest.raises(_Stop):
                    await asyncio.wait_for(job, 10.0)  # the read's own timeout is 30 s
            assert not client._robot._in_flight and client.stats.sent == 1
            assert client.stats.retries == 0 and client.stats.timeouts == 0
