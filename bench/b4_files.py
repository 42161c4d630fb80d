"""Benchmark 4, file transfer: a 1 MiB file and 200 small job files, downloaded and uploaded, by our
client beside a minimal lock-step socket loop (one block, one ACK; PROTOCOL.md §9.3) on the same
simulator (a separate process). Goal: our MB/s within 0.8x of the loop's (ratio >= 0.8).
Every downloaded byte is compared with what the simulator was seeded with.

Issue 14 adds the peer, yrcom 0.3.1's ``HsesFileClient`` (``read_file`` / ``write_file``, its
success path), taking turns with the others, and a second simulator with a controller's service
time (15 ms per datagram, ``service_ms``; 64 KiB and 50 job files, 5 rounds): there every
contender is lock-step and the figures are wall times per transfer. Goal: ours >= the best peer
and >= 0.9x the lock-step loop. Each figure is the median of its rounds (15 at 0 ms), the
contenders' order turning every round, the small files done in slices of 10 with the contenders
taking turns slice by slice; ``range_s`` gives each one's fastest and slowest round.
"""

from __future__ import annotations

import asyncio
import socket
import statistics
import struct
import tempfile
import time
from pathlib import Path

from hses_tui.client import ClientConfig, HSESClient, Permissions
from hses_tui.client.blocking import BlockingClient
from hses_tui.client.blocking import run as run_blocking
from hses_tui.protocol import LAST_BLOCK, Service, file_ack, file_data, file_request, split_blocks

from .common import LOOPBACK, Row, SimProcess, cpu_now
from .simproc import BIG_FILE, SMALL_JOBS, big_file, small_job

NAME = "4 file transfer"
_BLOCK = struct.Struct("<I")


class LockStep:
    """The baseline: a blocking socket doing the file-port flows with no checks beyond the block number."""

    def __init__(self, port: int) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind((LOOPBACK, 0))
        self.sock.settimeout(2.0)
        self.target = (LOOPBACK, port)
        self.rid = 0

    def close(self) -> None:
        self.sock.close()

    def _next_id(self) -> int:
        self.rid = self.rid % 255 + 1
        return self.rid

    def download(self, name: str) -> bytes:
        rid = self._next_id()
        sock, target = self.sock, self.target
        sock.sendto(file_request(Service.FILE_SAVE, rid, name.encode()), target)
        ack = bytearray(file_ack(Service.FILE_SAVE, rid, 0))
        chunks = []
        while True:
            answer = sock.recv(1024)
            if answer[11] != rid or answer[25] != 0:
                raise RuntimeError(f"baseline download {name}: bad answer")
            ack[16 - 4:16] = answer[12:16]
            sock.sendto(ack, target)
            chunks.append(answer[32:])
            if _BLOCK.unpack_from(answer, 12)[0] & LAST_BLOCK:
                return b"".join(chunks)

    def upload(self, name: str, data: bytes) -> None:
        rid = self._next_id()
        sock, target = self.sock, self.target
        packets = [file_request(Service.FILE_LOAD, rid, name.encode())]
        packets += [file_data(Service.FILE_LOAD, rid, block & ~LAST_BLOCK, chunk, bool(block & LAST_BLOCK))
                    for block, chunk in split_blocks(data)]
        for packet in packets:
            sock.sendto(packet, target)
            answer = sock.recv(1024)
            if answer[11] != rid or answer[25] != 0 or answer[12:16] != packet[12:16]:
                raise RuntimeError(f"baseline upload {name}: bad answer")


def timed(fn) -> tuple[float, float]:
    cpu0, t0 = cpu_now(), time.perf_counter()
    fn()
    return time.perf_counter() - t0, cpu_now() - cpu0


async def atimed(coro) -> tuple[float, float]:
    cpu0, t0 = cpu_now(), time.perf_counter()
    await coro
    return time.perf_counter() - t0, cpu_now() - cpu0


def median_pair(samples: list[tuple[float, float]]) -> tuple[float, float]:
    return statistics.median(w for w, _ in samples), statistics.median(c for _, c in samples)


def spread(samples: list[tuple[float, float]]) -> str:
    """The wall times' range over the rounds, in seconds (the medians are the figures)."""
    walls = [w for w, _ in samples]
    return f"{min(walls):.3g}-{max(walls):.3g}"


def follow_missed(client: HSESClient) -> int:
    """The asyncio client's follow waits that saw nothing so far (transport.Port.missed): each
    sends the next datagrams through the event loop for a while (the back-off)."""
    return sum(port.missed for port in client._file.ports)


def _peer(file_port: int):
    try:
        import yrcom
    except ImportError:
        return None
    peer = yrcom.HsesFileClient(LOOPBACK, port=file_port, timeout=2.0)
    peer.open()
    return peer


def run(quick: bool = False, smoke: bool = False) -> list[Row]:
    rows = _run(0.0, quick, smoke)
    if not smoke:
        rows += _run(15.0, quick, smoke)
    return rows


def _run(service_ms: float, quick: bool, smoke: bool) -> list[Row]:
    served = f" ({service_ms:g} ms service)" if service_ms else ""
    if service_ms:  # about 2 service times per block: 1 MiB is a minute per transfer
        # Several rounds of a smaller file rather than one of a large one: at a controller's pace
        # every contender waits the same 15 ms per datagram, and the spread between rounds (the
        # machine's load) is what a single round would report as a difference.
        jobs = 10 if quick else 50
        repeats = 1 if quick else 5
        big_size = 64 * 1024
    else:
        jobs = 3 if smoke else 20 if quick else SMALL_JOBS
        repeats = 1 if smoke else 3 if quick else 15
        big_size = len(big_file())
    big_name = f"BIG{big_size // 1024}.BIN" if service_ms else BIG_FILE
    big_label = f"{big_size // 1024} KiB" if service_ms else "1 MiB"
    big = big_file(big_size)
    small = {f"J{n:04d}.JBI": small_job(n) for n in range(jobs)}
    small_bytes = sum(map(len, small.values()))
    samples: dict[str, list[tuple[float, float]]] = {}
    missed_by: dict[str, int] = {}  # the asyncio client's follow waits that saw nothing, by case
    faults = {"service_ms": service_ms} if service_ms else {}
    with SimProcess(config={"motion": False}, faults=faults, files=True) as sim, \
            tempfile.TemporaryDirectory() as tmp:
        robot_port, file_port = sim.addresses[0]
        folder = Path(tmp)
        (folder / "UPBIG.BIN").write_bytes(big)
        for name, data in small.items():
            (folder / ("U" + name[1:])).write_bytes(data)
        loop = LockStep(file_port)
        peer = _peer(file_port)

        # Each case takes the names to do (the small files come in slices, see below).
        def base_dl_big(names):
            assert loop.download(big_name) == big

        def peer_dl_big(names):
            assert peer.read_file(big_name) == big

        def peer_dl_small(names):
            for name in names:
                assert peer.read_file(name) == small[name]

        def peer_up_big(names):
            peer.write_file("PEERBIG.BIN", (folder / "UPBIG.BIN").read_bytes())

        def peer_up_small(names):
            for name in names:
                peer.write_file("P" + name[1:], (folder / ("U" + name[1:])).read_bytes())

        def base_dl_small(names):
            for name in names:
                assert loop.download(name) == small[name]

        def base_up_big(names):
            # Like ours, the loop uploads what is on disk (read at the start of each upload).
            loop.upload("BASEBIG.BIN", (folder / "UPBIG.BIN").read_bytes())

        def base_up_small(names):
            for name in names:
                loop.upload("B" + name[1:], (folder / ("U" + name[1:])).read_bytes())

        async def measure() -> None:
            config = ClientConfig(LOOPBACK, robot_port=robot_port, file_port=file_port)
            client = HSESClient(config, Permissions(writes=True))
            blocking = BlockingClient(config, Permissions(writes=True))
            with blocking:
                await with_client(client, blocking)

        async def with_client(client, blocking) -> None:
            async with client:
                loop.download("HOME.JBI")  # warm-up of both
                await client.read_file("HOME.JBI")

                async def dl_big(names):
                    assert await client.read_file(big_name) == big

                async def dl_small(names):
                    for name in names:
                        assert await client.read_file(name) == small[name]

                async def up_big(names):
                    await client.upload(folder / "UPBIG.BIN")

                async def up_small(names):
                    for name in names:
                        await client.upload(folder / ("U" + name[1:]))

                def blk_dl_big(names):
                    assert run_blocking(blocking.read_file(big_name)) == big

                def blk_dl_small(names):
                    for name in names:
                        assert run_blocking(blocking.read_file(name)) == small[name]

                def blk_up_big(names):
                    run_blocking(blocking.upload(folder / "UPBIG.BIN", "BLKBIG.BIN"))

                def blk_up_small(names):
                    for name in names:
                        run_blocking(blocking.upload(folder / ("U" + name[1:]), "K" + name[1:]))

                everything = [list(small)]
                # The small files in slices of 10, the contenders taking turns slice by slice: a
                # burst of other load on the machine then falls on all of them alike.
                slices = [list(small)[i:i + 10] for i in range(0, len(small), 10)]
                cases = (("download 1 MiB", base_dl_big, dl_big, peer_dl_big, blk_dl_big, everything),
                         ("download small", base_dl_small, dl_small, peer_dl_small, blk_dl_small, slices),
                         ("upload 1 MiB", base_up_big, up_big, peer_up_big, blk_up_big, everything),
                         ("upload small", base_up_small, up_small, peer_up_small, blk_up_small, slices))
                # Baseline, peer and ours take turns, each case several times: the median of each
                # resists the other load of a shared machine. The order turns every round (and
                # every slice), so no contender always follows the same one.
                turn = 0
                for round_ in range(repeats):
                    for what, base, ours, theirs, blk, parts in cases:
                        turns = [("base", base, False), ("peer", theirs, False),
                                 ("ours", ours, True), ("blocking", blk, False)]
                        if peer is None:
                            del turns[1]
                        spent = {who: (0.0, 0.0) for who, _, _ in turns}
                        for names in parts:
                            shift = turn % len(turns)
                            turn += 1
                            for who, fn, is_async in turns[shift:] + turns[:shift]:
                                missed = follow_missed(client)
                                wall, cpu = await atimed(fn(names)) if is_async else timed(lambda: fn(names))
                                spent[who] = (spent[who][0] + wall, spent[who][1] + cpu)
                                if is_async:
                                    missed_by[what] = missed_by.get(what, 0) + follow_missed(client) - missed
                        for who, sample in spent.items():
                            samples.setdefault(f"{who} {what}", []).append(sample)
                # What `hses-tui files get` / backup do: to disk, atomically (temp file, fsync, rename).
                for n in range(repeats if not service_ms else 0):
                    samples.setdefault("ours download 1 MiB to disk", []).append(
                        await atimed(client.download(BIG_FILE, folder / f"got{n}.bin")))
                    assert (folder / f"got{n}.bin").read_bytes() == big
                assert await client.read_file("UPBIG.BIN") == big  # the upload arrived whole

        try:
            asyncio.run(measure())
        finally:
            loop.close()
            if peer is not None:
                peer.close()
    results = {key: median_pair(value) for key, value in samples.items()}
    rows = []
    for what, size in (("download 1 MiB", len(big)), ("download small", small_bytes),
                       ("upload 1 MiB", len(big)), ("upload small", small_bytes)):
        (o_wall, o_cpu), (b_wall, b_cpu) = results["ours " + what], results["base " + what]
        label = what.replace("small", f"{jobs} job files").replace("1 MiB", big_label) + served
        extra = {"bytes": size, "cpu_s": o_cpu, "baseline_cpu_s": b_cpu, "seconds": o_wall,
                 "baseline_seconds": b_wall, "repeats": repeats,
                 "range_s": spread(samples["ours " + what]),
                 "baseline_range_s": spread(samples["base " + what]),
                 "follow_missed": missed_by.get(what, 0)}
        rows.append(Row(NAME, f"{label}, asyncio client: MB/s", size / o_wall / 1e6, "MB/s",
                        size / b_wall / 1e6, "lock-step socket loop", ">= 0.9x",
                        size / o_wall >= 0.9 * size / b_wall, extra))
        k_wall, k_cpu = results["blocking " + what]
        rows.append(Row(NAME, f"{label}, blocking driver: MB/s", size / k_wall / 1e6, "MB/s",
                        size / b_wall / 1e6, "lock-step socket loop", ">= 0.9x",
                        size / k_wall >= 0.9 * size / b_wall,
                        {"cpu_s": k_cpu, "baseline_cpu_s": b_cpu, "seconds": k_wall,
                         "range_s": spread(samples["blocking " + what])}))
        if "peer " + what in results:
            p_wall, p_cpu = results["peer " + what]
            # 2 % of noise allowed: at 15 ms service every contender waits the same lock-step
            for who, wall_s, cpu_s in (("asyncio client", o_wall, o_cpu), ("blocking driver", k_wall, k_cpu)):
                rows.append(Row(NAME, f"{label}, {who}: beside the peer", size / wall_s / 1e6, "MB/s",
                                size / p_wall / 1e6, "yrcom 0.3.1", ">= 1.0x (2 % noise)",
                                wall_s <= p_wall * 1.02,
                                {"peer_seconds": p_wall, "peer_cpu_s": p_cpu, "seconds": wall_s,
                                 "cpu_s": cpu_s, "peer_range_s": spread(samples["peer " + what])}))
    if not service_ms:
        o_wall, _ = results["ours download 1 MiB to disk"]
        b_wall, _ = results["base download 1 MiB"]
        rows.append(Row(NAME, "download 1 MiB to disk (atomic): MB/s", len(big) / o_wall / 1e6, "MB/s",
                        len(big) / b_wall / 1e6, "lock-step socket loop (memory)"))
    return rows
