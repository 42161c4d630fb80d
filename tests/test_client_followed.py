"""One-block files begun inside the file port's follow (client/followed.py), on real UDP.

The asyncio client reads a small file begun by the task that the follow resumed as one plain
function; anything but the expected answers goes to the general transfer in the state reached.
Against a simulator on a thread of its own (it answers while the follow waits; the follow's
bounds generous, as a loaded machine needs): no transfer object per small file, and each other
case (an error answer, a second block, the size limit, copies and strays, a request or a last
ACK never answered) ends as the general transfer ends it: same errors, same counts, nothing
stored that should not be, OUTCOME UNKNOWN when the only block's ACK never came.
"""

from __future__ import annotations

import asyncio
import contextlib
import socket
import threading
from pathlib import Path

import pytest
from cli_helpers import ThreadedSim
from test_client_transfers import generous_follow

from hses_tui.client import (ClientConfig, HSESClient, Permissions, TransferError, TransferTooLarge,
                             followed)
from hses_tui.protocol import LAST_BLOCK, ControllerError, Service
from hses_tui.sim import Faults, SimConfig
from reliability.transfers import job_of

LOAD_ANSWER = Service.FILE_LOAD | 0x80


class AckDropper:
    """Between the client and the simulator's file port, on a thread: passes every datagram, but
    drops the controller's ACKs of a load's last block while ``dropping`` (a lost answer)."""

    def __init__(self, target: tuple[str, int]) -> None:
        self.target = target
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.05)
        self.client: tuple | None = None
        self.dropping = False
        self.dropped = 0
        self._stop = False
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    @property
    def port(self) -> int:
        return self.sock.getsockname()[1]

    def _run(self) -> None:
        while not self._stop:
            try:
                data, addr = self.sock.recvfrom(65535)
            except (TimeoutError, OSError):
                continue
            if addr == self.target:
                last_ack = (len(data) == 32 and data[24] == LOAD_ANSWER
                            and int.from_bytes(data[12:16], "little") & LAST_BLOCK)
                if last_ack and self.dropping:
                    self.dropped += 1
                elif self.client is not None:
                    self.sock.sendto(data, self.client)
            else:
                self.client = addr
                self.sock.sendto(data, self.target)

    def close(self) -> None:
        self._stop = True
        self._thread.join(5)
        self.sock.close()


@contextlib.asynccontextmanager
async def followed_client(proxy: bool = False, **client_kw):
    """A client on a simulator served from a thread of its own (through an AckDropper if asked)."""
    sim = ThreadedSim(SimConfig(motion=False))
    dropper = None
    try:
        running = sim.running
        file_port = running.file_address[1]
        if proxy:
            dropper = AckDropper(("127.0.0.1", file_port))
            file_port = dropper.port
        kw = {"timeout": 0.5, "file_timeout": 0.5, **client_kw}
        client = HSESClient(ClientConfig("127.0.0.1", robot_port=running.robot_address[1],
                                         file_port=file_port, **kw), Permissions(writes=True))
        async with client:
            yield sim, client, dropper
    finally:
        if dropper is not None:
            dropper.close()
        sim.close()


async def into_a_follow(client: HSESClient, expected: bytes, name: str = "MASTER.JBI") -> None:
    """Small files until the task's next file is begun inside the reader callback's follow (the
    first one's answer is taken inside it; a second one for a margin)."""
    for _ in range(2):
        assert await client.read_file(name) == expected


def count_handovers(monkeypatch) -> list[str]:
    """What each one-block file begun in a follow became: 'done', or 'general' (handed over)."""
    seen: list[str] = []
    for name in ("read", "load"):
        original = getattr(followed, name)

        def counted(*args, _original=original):
            outcome = _original(*args)
            seen.append("done" if outcome is None or type(outcome) is bytes else "general")
            return outcome

        monkeypatch.setattr(followed, name, counted)
    return seen


def count_transfers(monkeypatch) -> list[int]:
    """How many transfer objects (blocks.Download / Upload) were made."""
    from hses_tui.client import blocks

    made = [0]
    original = blocks._Transfer.__init__

    def counted(self, *args, **kwargs) -> None:
        made[0] += 1
        original(self, *args, **kwargs)

    monkeypatch.setattr(blocks._Transfer, "__init__", counted)
    return made


async def test_small_files_in_a_follow_make_no_transfer_object_each(tmp_path: Path,
                                                                     monkeypatch) -> None:
    generous_follow(monkeypatch)
    source = tmp_path / "UP.JBI"
    source.write_bytes(job_of(300))
    async with followed_client() as (sim, client, _):
        expected = sim.state.files.get("MASTER.JBI")
        made = count_transfers(monkeypatch)
        for n in range(20):
            assert await client.read_file("MASTER.JBI") == expected
            assert await client.upload(source, f"UP{n:02d}.JBI") == f"UP{n:02d}.JBI"
        assert all(sim.state.files.get(f"UP{n:02d}.JBI") == source.read_bytes() for n in range(20))
        stats = client.stats
        assert stats.discarded_late == stats.discarded_duplicate == stats.discarded_foreign == 0
        assert stats.answered >= 60 and not client.transferring
    # Before: a Download or Upload (and its Waiter) per file: 40. Now only the first file, begun
    # outside a follow, has one.
    assert made[0] <= 3, made[0]


async def test_a_runs_first_small_file_is_followed_from_the_task(monkeypatch) -> None:
    generous_follow(monkeypatch)
    async with followed_client() as (sim, client, _):
        expected = sim.state.files.get("MASTER.JBI")
        seen = count_handovers(monkeypatch)
        made = count_transfers(monkeypatch)
        for _ in range(3):
            assert await client.read_file("MASTER.JBI") == expected
            await asyncio.sleep(0)  # the loop's turn: whatever follow there was is over
            port = client._file.current
            # The loop's reads never block: the task's follow ended with the loop's turn.
            assert port._follow_end == 0.0 and not port.sock.getblocking()
    # Before: the first file of a run was awaited through the loop (a transfer object each).
    assert made[0] == 0 and seen == ["done"] * 3, (made[0], seen)


async def test_a_small_file_begun_with_the_budget_spent_gives_the_loop_its_turn_first(
        tmp_path: Path, monkeypatch) -> None:
    generous_follow(monkeypatch)
    source = tmp_path / "UP.JBI"
    source.write_bytes(job_of(300))
    async with followed_client() as (sim, client, _):
        expected = sim.state.files.get("MASTER.JBI")
        made = count_transfers(monkeypatch)
        turns = [0]
        loop = asyncio.get_running_loop()
        ticks = []

        def tick() -> None:  # a handle of the loop's: it runs only when the loop has its turn
            ticks.append(1)

        assert await client.read_file("MASTER.JBI") == expected  # a follow under way from here
        for n in range(10):
            loop.call_soon(tick)
            before = len(ticks)
            for port in client._file.ports:
                if port._follow_end:
                    port._follow_end = 1e-9  # as if the task had run on for the whole budget
            assert await client.read_file("MASTER.JBI") == expected
            await client.upload(source, f"SPENT{n}.JBI")
            turns[0] += len(ticks) > before
        assert all(sim.state.files.get(f"SPENT{n}.JBI") == source.read_bytes() for n in range(10))
    # Each time the loop had its turn before the file, and the file was still followed from the
    # task (before: awaited through the loop, a transfer object each time).
    assert turns[0] == 10 and made[0] == 0, (turns[0], made[0])


async def test_a_runs_second_small_file_is_begun_inside_the_follow(monkeypatch) -> None:
    from hses_tui.client import transport

    generous_follow(monkeypatch)
    monkeypatch.setattr(transport, "_DONTWAIT", 0)  # no follow begun by a task (as on Windows)
    async with followed_client() as (sim, client, _):
        expected = sim.state.files.get("MASTER.JBI")
        seen = count_handovers(monkeypatch)
        made = count_transfers(monkeypatch)
        for _ in range(3):
            assert await client.read_file("MASTER.JBI") == expected
    # The first file's answer comes in a reader callback, which takes it inside its follow: the
    # task it resumes begins the second file there. Before: the answer was taken first and the
    # follow begun after, so the second file was begun outside it (two transfer objects).
    assert made[0] == 1 and seen == ["done", "done"], (made[0], seen)


async def test_a_followed_files_other_answers_end_as_the_general_transfer_ends_them(
        tmp_path: Path, monkeypatch) -> None:
    generous_follow(monkeypatch)
    small = tmp_path / "UP.JBI"
    small.write_bytes(job_of(300))
    async with followed_client() as (sim, client, _):
        expected = sim.state.files.get("MASTER.JBI")
        two_blocks = job_of(700)
        sim.state.files.put("TWO.JBI", two_blocks)
        seen = count_handovers(monkeypatch)

        async def in_a_follow(action):
            """``action`` begun by the task a follow resumed (after small files)."""
            await into_a_follow(client, expected)
            return await action()

        # The controller's refusal (no such file): the Download says it, as always.
        with pytest.raises(ControllerError):
            await in_a_follow(lambda: client.read_file("NOSUCH.JBI"))
        # A file of two blocks: the first block is the Download's, which reads on.
        assert await in_a_follow(lambda: client.read_file("TWO.JBI")) == two_blocks
        assert seen[-1] == "general" and seen.count("general") == 2
        # Every answer twice, and the previous answer before each (strays): sorted, counted,
        # the transfers take theirs.
        sim.running.faults = Faults(duplicate=1.0, stray=1.0)
        for n in range(5):
            assert await in_a_follow(lambda: client.read_file("MASTER.JBI")) == expected
            await in_a_follow(lambda: client.upload(small, f"DUP{n}.JBI"))
            assert sim.state.files.get(f"DUP{n}.JBI") == small.read_bytes()
        sim.running.faults = Faults()
        stats = client.stats
        assert stats.discarded_duplicate + stats.discarded_late > 0
        handed = seen.count("general")
        assert handed > 2  # the copies came where the next answer was expected
        # Every answer an error: the upload is refused and nothing is stored.
        sim.running.faults = Faults(error_everything=1.0)
        with pytest.raises(ControllerError):
            await in_a_follow(lambda: client.upload(small, "REFUSED.JBI"))
        sim.running.faults = Faults()
        assert sim.state.files.get("REFUSED.JBI") is None
        assert seen.count("general") == handed + 1
        assert await in_a_follow(lambda: client.read_file("MASTER.JBI")) == expected  # still usable
    assert not client.transferring


async def test_a_followed_download_stops_at_the_size_limit(monkeypatch) -> None:
    generous_follow(monkeypatch)
    async with followed_client(max_download_size=200) as (sim, client, _):
        sim.state.files.put("SMALL.JBI", job_of(150))
        sim.state.files.put("LARGER.JBI", job_of(400))  # one block, past the limit
        seen = count_handovers(monkeypatch)
        await into_a_follow(client, sim.state.files.get("SMALL.JBI"), "SMALL.JBI")
        with pytest.raises(TransferTooLarge):
            await client.read_file("LARGER.JBI")
        assert seen[-1] == "general"
        assert await client.read_file("SMALL.JBI") == sim.state.files.get("SMALL.JBI")


async def test_a_followed_upload_whose_only_block_is_not_acknowledged_is_outcome_unknown(
        tmp_path: Path, monkeypatch) -> None:
    from hses_tui.client import transport

    monkeypatch.setattr(transport, "_FOLLOW_WAIT_S", 0.3, raising=False)
    monkeypatch.setattr(transport, "_FOLLOW_BUDGET_S", 60.0, raising=False)
    source = tmp_path / "UP.JBI"
    source.write_bytes(job_of(300))
    async with followed_client(proxy=True, file_timeout=0.1, block_retries=2) as (
            sim, client, dropper):
        expected = sim.state.files.get("MASTER.JBI")
        seen = count_handovers(monkeypatch)
        sent: list[bytes] = []
        await into_a_follow(client, expected)
        client._file.on_send = sent.append
        dropper.dropping = True
        with pytest.raises(TransferError, match="may or may not have stored") as caught:
            await client.upload(source, "LOST.JBI")
        dropper.dropping = False
        assert caught.value.outcome_unknown
        assert seen[-1] == "general"
        # The request once; the only block first and then repeated as configured (2), each ACK
        # lost; nothing sent again after the end.
        assert len(sent) == 4 and sent[1] == sent[2] == sent[3] and dropper.dropped == 3
        assert sim.state.files.get("LOST.JBI") == source.read_bytes()  # stored: hence "unknown"
        assert await client.read_file("MASTER.JBI") == expected


async def test_a_followed_upload_whose_request_is_never_answered_stores_nothing(
        tmp_path: Path, monkeypatch) -> None:
    from hses_tui.client import transport

    monkeypatch.setattr(transport, "_FOLLOW_WAIT_S", 0.3, raising=False)
    monkeypatch.setattr(transport, "_FOLLOW_BUDGET_S", 60.0, raising=False)
    source = tmp_path / "UP.JBI"
    source.write_bytes(job_of(300))
    async with followed_client(file_timeout=0.1, block_retries=2) as (sim, client, _):
        expected = sim.state.files.get("MASTER.JBI")
        seen = count_handovers(monkeypatch)
        await into_a_follow(client, expected)
        sim.running.faults = Faults(answer_loss=1.0)
        with pytest.raises(TransferError, match="not stored") as caught:
            await client.upload(source, "NEVER.JBI")
        sim.running.faults = Faults()
        assert not caught.value.outcome_unknown
        assert seen[-1] == "general"
        assert sim.state.files.get("NEVER.JBI") is None
        assert await client.read_file("MASTER.JBI") == expected
