"""A file of one block on the blocking driver (client/oneblock.py): the good case is one function,
and everything else goes on as the general transfer with the same rules.

Real UDP on loopback; the simulator serves from the test's loop, the blocking client runs in a
worker thread. What is checked: per small file no transfer object, no Waiter, no answer decoding
or sorting call (the guard, issue 14); the bytes sent are the codec's; and with the network's
faults on the file port (loss, copies, late copies, strays, reordering, truncation) every file
is right or the error says what became of it, every stray is counted, and an upload is never
said to be stored, or not stored, wrongly.
"""

from __future__ import annotations

import asyncio
import random
import signal
import time
from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st

from hses_tui.client import (ClientConfig, Permissions, TransferCancelled,
                             TransferError, Unreachable)
from hses_tui.client.blocking import BlockingClient, run
from hses_tui.protocol import LAST_BLOCK, ControllerError, Service, file_ack, file_data, file_request
from hses_tui.sim import Faults, SimConfig

from cli_helpers import sim  # noqa: F401 (the simulator on a thread: signals need the main thread)
from sim_helpers import LOOPBACK, running_sim

SAVE, LOAD = Service.FILE_SAVE, Service.FILE_LOAD


def blocking(sim, **config) -> BlockingClient:
    config.setdefault("timeout", 0.2)
    return BlockingClient(ClientConfig(LOOPBACK, robot_port=sim.robot_address[1],
                                       file_port=sim.file_address[1], **config),
                          Permissions(writes=True))


def small(n: int) -> bytes:
    return b"/JOB\r\n//NAME J%d\r\n" % n + b"NOP\r\n" * (1 + n % 88) + b"END\r\n"  # 30-470 bytes


async def test_a_one_block_file_is_one_function_with_the_codecs_bytes(tmp_path: Path) -> None:
    """10 downloads, 2 downloads into a folder and 10 uploads of one block: no Download or
    Upload, no Waiter, no decode_answer or Port._sort per answer (the good case is recognised by
    one comparison of the fields they check); the datagrams are the codec's, the files whole."""
    from hses_tui.client import blocks as B
    from hses_tui.client import blocking as BL
    from hses_tui.client import transport as T
    from hses_tui.client import waiter as W

    calls: dict[str, int] = {}
    patched = [(B.Download, "__init__"), (B.Upload, "__init__"), (W.Waiter, "__init__"),
               (T.Port, "_sort"), (BL._BlockingPort, "_next")]

    def counting(cls, name):
        original = getattr(cls, name)
        calls[f"{cls.__name__}.{name}"] = 0

        def counted(*args, **kwargs):
            calls[f"{cls.__name__}.{name}"] += 1
            return original(*args, **kwargs)
        return original, counted

    for i in range(10):
        (tmp_path / f"U{i}.JBI").write_bytes(small(i * 9))
    async with running_sim(SimConfig(motion=False)) as sim:
        for i in range(10):
            sim.state.files.put(f"J{i}.JBI", small(i * 10))
        with blocking(sim) as client:
            def transfers() -> tuple[list[bytes], list[list[bytes]]]:
                sent: list[bytes] = []
                client._file.on_send = sent.append
                originals = []
                for cls, name in patched:
                    original, counted = counting(cls, name)
                    originals.append((cls, name, original))
                    setattr(cls, name, counted)
                decode = T.decode_answer
                T.decode_answer = counted_decode = lambda data: (calls.__setitem__(
                    "decode_answer", calls.get("decode_answer", 0) + 1), decode(data))[1]
                try:
                    datagrams = []
                    files = []
                    for i in range(10):
                        sent.clear()
                        files.append(run(client.read_file(f"J{i}.JBI")))
                        datagrams.append(list(sent))
                        sent.clear()
                        run(client.upload(tmp_path / f"U{i}.JBI", f"K{i}.JBI"))
                        datagrams.append(list(sent))
                    run(client.download("J1.JBI", tmp_path / "down"))
                    run(client.download("J2.JBI", tmp_path / "down"))
                    return files, datagrams
                finally:
                    assert T.decode_answer is counted_decode
                    T.decode_answer = decode
                    for cls, name, original in originals:
                        setattr(cls, name, original)

            (tmp_path / "down").mkdir()
            downloaded, datagrams = await asyncio.to_thread(transfers)
            stats = client.stats
        for i in range(10):
            assert sim.state.files.get(f"K{i}.JBI") == small(i * 9)
    assert downloaded == [small(i * 10) for i in range(10)]
    assert (tmp_path / "down" / "J2.JBI").read_bytes() == small(20)
    for i in range(10):
        down, up = datagrams[2 * i], datagrams[2 * i + 1]
        rid = down[0][11]
        assert down == [file_request(SAVE, rid, b"J%d.JBI" % i), file_ack(SAVE, rid, LAST_BLOCK | 1)]
        rid = up[0][11]
        assert up == [file_request(LOAD, rid, b"K%d.JBI" % i),
                      file_data(LOAD, rid, 1, small(i * 9), True)]
    assert stats.answered == 10 + 2 + 2 * 10 and stats.sent == 2 * 22
    assert sum(calls.values()) == 0, calls


async def test_what_is_not_one_good_block_goes_on_as_the_general_transfer(tmp_path: Path) -> None:
    """Two blocks (480 bytes), a missing file (refused), a 479-byte upload and a 480-byte one:
    each as the general transfer would end it."""
    content = random.Random(3).randbytes(480)
    (tmp_path / "TWO.DAT").write_bytes(content)
    (tmp_path / "ONE.DAT").write_bytes(content[:479])
    async with running_sim(SimConfig(motion=False)) as sim:
        sim.state.files.put("TWO.DAT", content)
        with blocking(sim) as client:
            def transfers() -> tuple[bytes, BaseException]:
                two = run(client.read_file("TWO.DAT"))
                with pytest.raises(ControllerError) as missing:
                    run(client.read_file("NONE.DAT"))
                run(client.upload(tmp_path / "ONE.DAT", "UP1.DAT"))
                run(client.upload(tmp_path / "TWO.DAT", "UP2.DAT"))
                return two, missing.value

            two, missing = await asyncio.to_thread(transfers)
            in_use = client._file.ports[0].book.in_use
        assert sim.state.files.get("UP1.DAT") == content[:479]
        assert sim.state.files.get("UP2.DAT") == content
    assert two == content
    assert "NONE.DAT" in str(missing)
    assert in_use == 0  # every id given back


async def test_one_block_files_through_the_networks_faults_are_right_or_say_why(
        tmp_path: Path) -> None:
    """Loss, copies, late copies, strays, reordering and truncated answers on the file port:
    every download is the file or an error; every upload that returns is stored as sent, one
    that says 'not stored' is not, and the others say OUTCOME UNKNOWN; the copies and strays are
    counted, never taken."""
    faults = Faults(loss=0.05, duplicate=0.2, late_duplicate=0.2, late_duplicate_ms=(1.0, 60.0),
                    stray=0.2, reorder=0.05, reorder_hold_ms=20.0, truncate=0.05, seed=1)
    contents = {f"J{n:03d}.JBI": small(n) for n in range(60)}
    for n in range(30):
        (tmp_path / f"U{n:03d}.JBI").write_bytes(small(n + 40))
    async with running_sim(SimConfig(motion=False), faults) as sim:
        for name, data in contents.items():
            sim.state.files.put(name, data)
        with blocking(sim, file_timeout=0.1, retries=3, block_retries=3) as client:
            def transfers() -> tuple[dict, dict]:
                read: dict[str, object] = {}
                for name in contents:
                    try:
                        read[name] = run(client.read_file(name))
                    except (Unreachable, TransferError) as error:
                        read[name] = error
                stored: dict[str, object] = {}
                for n in range(30):
                    try:
                        stored[f"A{n:03d}.JBI"] = run(client.upload(tmp_path / f"U{n:03d}.JBI",
                                                                     f"A{n:03d}.JBI"))
                    except (TransferError, ControllerError) as error:
                        stored[f"A{n:03d}.JBI"] = error
                return read, stored

            read, stored = await asyncio.to_thread(transfers)
            stats = client.stats
            in_use = sum(port.book.in_use for port in client._file.ports)
        uploaded = {name: sim.state.files.get(name) for name in stored}
    wrong = [name for name, value in read.items()
             if isinstance(value, bytes) and value != contents[name]]
    assert wrong == [] and sum(isinstance(v, bytes) for v in read.values()) >= 50, read
    for name, outcome in stored.items():
        source = small(int(name[1:4]) + 40)
        if outcome == name:
            assert uploaded[name] == source, name
        elif isinstance(outcome, TransferError) and not outcome.outcome_unknown:
            assert uploaded[name] is None, (name, outcome)
        else:
            assert uploaded[name] in (None, source), (name, outcome)
    assert sum(value == name for name, value in stored.items()) >= 20, stored
    assert stats.discarded_duplicate + stats.discarded_late + stats.discarded_foreign > 20, stats
    assert stats.timeouts >= 5, stats  # the losses: the general path's repeats and new attempts
    assert stats.discarded_malformed >= 1, stats  # the truncated answers
    assert in_use == 0


async def test_a_ctrl_c_in_a_one_block_upload_says_what_became_of_it(tmp_path: Path) -> None:
    """The interrupt hook raises in the wait for the request's answer: the block was never sent,
    the controller did not store the file; in the wait for the block's ACK: OUTCOME UNKNOWN.
    Either way the id is retired (the late answer counted, not taken)."""
    source = tmp_path / "UP.JBI"
    source.write_bytes(small(7))
    async with running_sim(SimConfig(motion=False)) as sim:
        with blocking(sim) as client:
            def interrupted_at(read: int) -> BaseException:
                reads = 0

                def ctrl_c() -> None:
                    nonlocal reads
                    reads += 1
                    if reads == read:
                        raise KeyboardInterrupt

                client._file.interrupt = ctrl_c
                try:
                    with pytest.raises(KeyboardInterrupt) as caught:
                        run(client.upload(source, f"UP{read}.JBI"))
                finally:
                    client._file.interrupt = None
                # The answer to what was sent comes to a closed exchange: counted late.
                assert client._file.ports[0].receive_one(time.monotonic() + 5.0)
                return caught.value.args[0]

            first = await asyncio.to_thread(interrupted_at, 1)
            second = await asyncio.to_thread(interrupted_at, 2)
            stats = client.stats
        assert "UP1.JBI" not in sim.state.files
        assert sim.state.files.get("UP2.JBI") == small(7)  # it was stored: 'may or may not'
    assert isinstance(first, TransferCancelled) and not first.outcome_unknown
    assert str(first) == (f"upload UP1.JBI: interrupted after 0 of {len(small(7))} bytes; the "
                          "last block was never sent, so the controller did not store the file.")
    assert isinstance(second, TransferCancelled) and second.outcome_unknown
    assert "interrupted after the last block was sent" in str(second)
    assert stats.discarded_late == 2 and stats.discarded_duplicate == 0


async def test_a_ctrl_c_in_a_one_block_download_saves_nothing(tmp_path: Path) -> None:
    async with running_sim(SimConfig(motion=False)) as sim:
        sim.state.files.put("J.JBI", small(3))
        with blocking(sim) as client:
            def interrupted() -> BaseException:
                def ctrl_c() -> None:
                    raise KeyboardInterrupt

                client._file.interrupt = ctrl_c
                try:
                    with pytest.raises(KeyboardInterrupt) as caught:
                        run(client.download("J.JBI", tmp_path))
                finally:
                    client._file.interrupt = None
                assert client._file.ports[0].receive_one(time.monotonic() + 5.0)
                return caught.value.args[0]

            error = await asyncio.to_thread(interrupted)
            stats = client.stats
    assert str(error) == "download J.JBI: interrupted. Nothing was saved."
    assert stats.discarded_late == 1 and list(tmp_path.iterdir()) == []


@settings(max_examples=400, deadline=None)
@given(st.integers(1, 255), st.binary(max_size=479), st.lists(st.tuples(st.integers(0, 40),
                                                                        st.integers(0, 255)),
                                                              max_size=3),
       st.integers(-3, 3))
def test_the_one_comparison_accepts_exactly_what_the_decoder_and_sort_accept(
        request_id: int, data: bytes, flips: list[tuple[int, int]], cut: int) -> None:
    """A save's only block, some header bytes changed and its length cut or grown: the fast
    path's comparison (oneblock._KEY against the expected fields) takes it exactly when
    decode_answer takes it with division 2, ACK 1, this id, block 1 | bit 31, the save's answer
    service, status 0 and no added status (what decode_answer and Port._sort require of it)."""
    from hses_tui.client import oneblock as O
    from hses_tui.protocol import AnswerPacket, ProtocolError, decode_answer

    datagram = bytearray(AnswerPacket(2, request_id, SAVE | 0x80, data=data,
                                      block=LAST_BLOCK | 1).encode())
    for at, value in flips:
        if at < len(datagram):
            datagram[at] = value
    datagram = bytes(datagram[:len(datagram) + cut] if cut < 0 else datagram + b"x" * cut)
    fast = (O.HEADER_SIZE <= len(datagram) <= O._LONGEST
            and O._KEY.unpack_from(datagram) == (O._HEAD, len(datagram) - O.HEADER_SIZE,
                                                  O._IDS[request_id], O._ONLY, O._SAVED))
    try:
        answer = decode_answer(datagram)
    except ProtocolError:
        slow = False
    else:
        slow = ((answer.division, answer.ack, answer.request_id, answer.block, answer.service,
                 answer.status, answer.added_status)
                == (2, 1, request_id, LAST_BLOCK | 1, SAVE | 0x80, 0, ()))
    assert fast == slow


def test_a_signal_between_the_only_block_sent_and_noted_waits_for_the_next_read(
        sim, tmp_path: Path, monkeypatch) -> None:  # noqa: F811 (cli_helpers' fixture)
    """SIGINT under the CLI's deferral (cli/interrupts.py) right after the only block of an
    upload left, before the upload noted it: held to the next read, so the upload says OUTCOME
    UNKNOWN, never 'the last block was never sent' (_send_block is a safe point)."""
    from hses_tui.cli.interrupts import DeferredInterrupts
    from hses_tui.client import oneblock as O

    source = tmp_path / "UP.JBI"
    source.write_bytes(small(5))
    readings = 0

    def clock() -> float:
        nonlocal readings
        readings += 1
        if readings == 2:  # the first after the request: the one in _send_block
            signal.raise_signal(signal.SIGINT)
        return time.monotonic()

    client = BlockingClient(ClientConfig("127.0.0.1", robot_port=sim.running.robot_address[1],
                                         file_port=sim.running.file_address[1], timeout=0.3,
                                         file_timeout=0.3), Permissions(writes=True))
    with client, pytest.raises(KeyboardInterrupt) as caught:
        with DeferredInterrupts() as interrupts:
            interrupts.attach(client)
            monkeypatch.setattr(O, "_monotonic", clock)
            run(client.upload(source, "UP.JBI"))
    what = caught.value.args[0]
    assert readings >= 2 and isinstance(what, TransferCancelled) and what.outcome_unknown, what
    assert "interrupted after the last block was sent" in str(what)
