"""File port of the simulator: list, save, load, delete; ACK rules, duplicates, out-of-sequence, timeouts."""

from __future__ import annotations

import pytest

from hses_tui.protocol import (LAST_BLOCK, AnswerPacket, Service, decode_answer, file_ack, file_data, file_request,
                               parse_file_list, split_blocks)
from hses_tui.sim import SimConfig, Simulator

from sim_helpers import running_sim, udp_peer

A = ("127.0.0.1", 50000)
B = ("127.0.0.1", 50001)
LIST, SAVE, LOAD, DELETE = Service.FILE_LIST, Service.FILE_SAVE, Service.FILE_LOAD, Service.FILE_DELETE
JOB = b"/JOB\r\n//NAME NEWJOB\r\n//POS\r\n///NPOS 0,0,0,0,0,0\r\n//INST\r\n///DATE 2024/05/14 08:30\r\n" \
      b"///ATTR SC,RW\r\n///GROUP1 RB1\r\nNOP\r\nTIMER T=1.00\r\nEND\r\n"


class Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def one(sim: Simulator, datagram: bytes, addr: tuple = A) -> AnswerPacket:
    answers = sim.handle_file(datagram, addr)
    assert len(answers) == 1, answers
    return decode_answer(answers[0])


def fetch(sim: Simulator, service: Service, data: bytes, rid: int = 1, addr: tuple = A) -> bytes:
    """Run a list / save to the end, ACKing every block; return the reassembled bytes."""
    packet = one(sim, file_request(service, rid, data), addr)
    out = b""
    while True:
        assert packet.ok, hex(packet.code)
        out += packet.data
        if packet.block & LAST_BLOCK:
            assert sim.handle_file(file_ack(service, rid, packet.block), addr) == []
            return out
        packet = one(sim, file_ack(service, rid, packet.block), addr)


def upload(sim: Simulator, name: bytes, data: bytes, rid: int = 2, size: int = 479) -> AnswerPacket:
    accept = one(sim, file_request(LOAD, rid, name))
    assert accept.ok and accept.block == 0  # block 0, no bit 31 (§9.2)
    answer = accept
    for block, chunk in split_blocks(data, size):
        answer = one(sim, file_data(LOAD, rid, block & ~LAST_BLOCK, chunk, bool(block & LAST_BLOCK)))
        if not answer.ok:
            return answer
        assert answer.block == block
    return answer


@pytest.fixture
def sim() -> Simulator:
    return Simulator(SimConfig(motion=False))


def test_list_patterns(sim: Simulator) -> None:
    jobs = parse_file_list(fetch(sim, LIST, b"*.JBI"))
    assert "MASTER.JBI" in jobs and "WELD-A01.JBI" in jobs and all(n.endswith(".JBI") for n in jobs)
    assert parse_file_list(fetch(sim, LIST, b"*.dat")) == ["VAR.DAT", "IONAME.DAT", "EXIONAME.DAT",
                                                        "VARNAME.DAT"]  # case-insensitive
    assert set(parse_file_list(fetch(sim, LIST, b"*"))) == set(sim.state.files.names())
    assert parse_file_list(fetch(sim, LIST, b"tool.cnd")) == ["TOOL.CND"]
    assert parse_file_list(fetch(sim, LIST, b"")) == jobs  # the manual: no pattern lists the jobs
    empty = one(sim, file_request(LIST, 3, b"*.XYZ"))
    assert (empty.ok, empty.block, empty.data) == (True, LAST_BLOCK | 1, b"")  # one empty block 0x8000_0001


def test_list_configurable_answers() -> None:
    strict = Simulator(SimConfig(motion=False, empty_pattern="error", no_match="error"))
    assert one(strict, file_request(LIST, 1, b"")).code == 0xE2A7
    assert one(strict, file_request(LIST, 1, b"*.XYZ")).code == 0xE2A7


def test_save_multiblock_and_repeated_ack(sim: Simulator) -> None:
    data = bytes(range(256)) * 5  # 1280 bytes: blocks 479, 479, 322
    sim.state.files.put("Big.Dat", data)
    assert fetch(sim, SAVE, b"BIG.DAT") == data  # case-insensitive lookup
    assert sim.state.files.names()[-1] == "Big.Dat"  # stored spelling preserved
    assert ("save", "BIG.DAT") in sim.counters.files
    first = one(sim, file_request(SAVE, 9, b"BIG.DAT"))
    assert first.block == 1 and len(first.data) == 479
    second = one(sim, file_ack(SAVE, 9, 1))
    again = one(sim, file_ack(SAVE, 9, 1))  # a repeated ACK of block 1: block 2 is sent again (§10)
    assert again.block == second.block == 2 and again.data == second.data
    assert one(sim, file_ack(SAVE, 9, 5)).code == 0xE4A1  # ACK of a block never sent
    assert sim.handle_file(file_ack(SAVE, 9, 2), A) == []  # the session is gone after the error


def test_save_errors(sim: Simulator) -> None:
    assert one(sim, file_request(SAVE, 1, b"NOFILE.JBI")).code == 0xE2B3
    assert one(Simulator(SimConfig(motion=False, missing_file_error=0xE29C)), file_request(SAVE, 1, b"X")).code \
        == 0xE29C
    assert one(sim, file_request(SAVE, 1, b"TEST.JBI\x00")).code == 0xE49D  # trailing NUL [H]
    assert one(sim, file_request(SAVE, 1, b"")).code == 0xE49D
    sim.state.files.put("EMPTY.DAT", b"")
    assert one(sim, file_request(SAVE, 1, b"EMPTY.DAT")).code == 0xE29C
    assert one(sim, file_request(0x20, 1, b"X")).code == 0xA000  # unknown file service
    backup = fetch(sim, SAVE, b"/SPDRV/CMOSBK.BIN")
    assert len(backup) == sim.config.cmos_backup_size


def test_load_then_select(sim: Simulator) -> None:
    data = JOB[:-5] + b"".join(b"TIMER T=0.10\r\n" for _ in range(120)) + b"END\r\n"  # 4 blocks
    final = upload(sim, b"NEWJOB.JBI", data)
    assert final.ok and final.block & LAST_BLOCK
    assert sim.state.files.get("newjob.jbi") == data
    assert b"NEWJOB" in sim.state.files.jobs() and sim.motion.find_job(b"newjob") == b"NEWJOB"
    assert sim.counters.files == [("load", "NEWJOB.JBI")]


def test_load_repeats_and_out_of_sequence(sim: Simulator) -> None:
    data = bytes(1000)
    blocks = split_blocks(data)
    assert one(sim, file_request(LOAD, 4, b"BLOB.BIN")).ok
    b1 = one(sim, file_data(LOAD, 4, 1, blocks[0][1], False))
    assert one(sim, file_data(LOAD, 4, 1, blocks[0][1], False)) == b1  # repeated block: re-ACK, not appended
    assert one(sim, file_data(LOAD, 4, 2, blocks[1][1], False)).block == 2
    last = one(sim, file_data(LOAD, 4, 3, blocks[2][1], True))
    assert last.ok and last.block == 3 | LAST_BLOCK
    assert one(sim, file_data(LOAD, 4, 3, blocks[2][1], True)) == last  # the final ACK is repeated too
    assert sim.state.files.get("BLOB.BIN") == data
    assert one(sim, file_request(LOAD, 5, b"GAP.BIN")).ok
    assert one(sim, file_data(LOAD, 5, 2, b"x", False)).code == 0xE4A1  # block 1 skipped
    assert "GAP.BIN" not in sim.state.files
    assert sim.handle_file(file_data(LOAD, 5, 1, b"x", True), A) == []  # session aborted: nothing answers


def test_load_refusals() -> None:
    sim = Simulator(SimConfig(motion=False, file_overwrite=False, load_needs_teach=True))
    assert one(sim, file_request(LOAD, 1, b"TEST.JBI")).code == 0xE28C
    assert one(sim, file_request(LOAD, 1, b"../X.JBI")).code == 0xE2A0
    sim.state.set_mode("PLAY")
    assert one(sim, file_request(LOAD, 1, b"NEW.JBI")).code == 0x2080
    sim.state.set_mode("TEACH")
    bad = upload(sim, b"BAD.JBI", b"NOT A JOB\r\n")
    assert bad.code == 0x5170 and "BAD.JBI" not in sim.state.files
    bad = upload(sim, b"BAD2.JBI", b"/JOB\r\n//NAME BAD2\r\nMOVJ C00000\r\n", rid=3)
    assert bad.code == 0x5130
    assert upload(Simulator(SimConfig(motion=False, validate_jobs=False)), b"ANY.JBI", b"x").ok


def test_delete(sim: Simulator) -> None:
    answer = one(sim, file_request(DELETE, 1, b"test.jbi"))
    assert answer.ok and answer.block == LAST_BLOCK and "TEST.JBI" not in sim.state.files
    assert one(sim, file_request(DELETE, 2, b"TEST.JBI")).code == 0xE2B3
    sim.state.set_mode("PLAY", remote=True)
    assert one(sim, file_request(DELETE, 3, b"MASTER.JBI")).code == 0x2080  # a YRC1000 in PLAY
    sim = Simulator(SimConfig(motion=False, load_needs_teach=False))  # PLAY allowed
    sim.state.set_mode("PLAY", remote=True)
    sim.state.servo = True
    sim.state.running = True  # the job being played back cannot be deleted
    assert one(sim, file_request(DELETE, 3, b"MASTER.JBI")).code == 0x2090


def test_files_need_remote_when_configured() -> None:
    sim = Simulator(SimConfig(motion=False, files_need_remote=True))
    for service, name in ((LIST, b"*.JBI"), (SAVE, b"TEST.JBI"), (LOAD, b"N.JBI"), (DELETE, b"TEST.JBI")):
        assert one(sim, file_request(service, 1, name)).code == 0xE2B2
    sim.state.remote = True
    assert one(sim, file_request(LIST, 1, b"*.JBI")).ok


def test_sessions_keyed_by_client_and_id(sim: Simulator) -> None:
    sim.state.files.put("BIG.DAT", b"a" * 1000)
    sim.state.files.put("OTHER.DAT", b"b" * 1000)
    a1 = one(sim, file_request(SAVE, 1, b"BIG.DAT"), A)
    b1 = one(sim, file_request(SAVE, 1, b"OTHER.DAT"), B)  # same id, other client: its own transfer
    assert a1.data[:1] == b"a" and b1.data[:1] == b"b"
    assert one(sim, file_ack(SAVE, 1, 1), A).data[:1] == b"a"
    assert one(sim, file_ack(SAVE, 1, 1), B).data[:1] == b"b"
    assert sim.handle_file(file_ack(SAVE, 2, 1), A) == []  # an id with no transfer: ignored


def test_abandoned_after_timeout() -> None:
    clock = Clock()
    sim = Simulator(SimConfig(motion=False), clock=clock)
    sim.state.files.put("BIG.DAT", b"a" * 1000)
    one(sim, file_request(SAVE, 1, b"BIG.DAT"))
    clock.now += 4.0
    assert one(sim, file_ack(SAVE, 1, 1)).block == 2  # progress within 5 s keeps it alive
    clock.now += 5.5
    assert sim.handle_file(file_ack(SAVE, 1, 2), A) == []  # over 5 s without progress: abandoned


def test_each_session_expires_by_its_own_last_progress() -> None:
    """Expiry looks only at the sessions least recently touched: one older but busy survives a
    newer idle one, and every idle one goes, however many finished loads wait beside them."""
    clock = Clock()
    sim = Simulator(SimConfig(motion=False), clock=clock)
    sim.state.files.put("BIG.DAT", b"a" * 2000)
    one(sim, file_request(SAVE, 1, b"BIG.DAT"))  # busy: ACKed below
    clock.now += 1.0
    one(sim, file_request(SAVE, 2, b"BIG.DAT"))  # idle from here on
    for rid in range(3, 40):  # finished loads keep their session (a repeated last block)
        assert one(sim, file_request(LOAD, rid, b"N%d.JBI" % rid)).ok
        assert one(sim, file_data(LOAD, rid, 1, JOB, True)).ok
    clock.now += 3.0
    assert one(sim, file_ack(SAVE, 1, 1)).block == 2  # id 1 progresses at 104
    clock.now += 1.5  # 105.5: id 2 idle for 4.5 s, still there
    assert one(sim, file_ack(SAVE, 2, 1)).block == 2
    clock.now += 5.1  # 110.6: id 1 idle 6.6 s, id 2 idle 5.1 s, the loads 9.6 s
    assert sim.handle_file(file_ack(SAVE, 2, 2), A) == []
    assert sim.handle_file(file_ack(SAVE, 1, 2), A) == []
    assert sim.files.sessions == {}


def test_hostile_names_are_listed_raw() -> None:
    sim = Simulator(SimConfig(motion=False, hostile_names=True))
    raw = fetch(sim, LIST, b"*")
    for name in (b"../x", b"/etc/passwd", b"NUL\x00NAME.JBI", b"\x07\x1b[31m", b"A" * 296, b"[bold]"):
        assert name in raw
    assert raw.count(b"\r\n") == len(sim.state.files)


async def test_file_transfer_over_udp() -> None:
    async with running_sim() as running, udp_peer(running.file_address) as peer:
        peer.send(file_request(LOAD, 6, b"UDP.JBI"))
        assert decode_answer(await peer.recv()).block == 0
        peer.send(file_data(LOAD, 6, 1, JOB, True))
        assert decode_answer(await peer.recv()).block == 1 | LAST_BLOCK
        assert running.state.files.get("UDP.JBI") == JOB
        peer.send(file_request(SAVE, 7, b"UDP.JBI"))
        block = decode_answer(await peer.recv())
        assert (block.data, block.block) == (JOB, 1 | LAST_BLOCK)
