"""Fix B prototype: the lock-step file transfer in a worker thread (blocking socket, per-block
timeout), awaited with ``asyncio.to_thread``, beside the client as is and the benchmark 4 loop.

``python -m bench.experiments.threaded_files [--repeats N]``: 1 MiB download and upload, the three
variants alternating, medians. The threaded variant is the ceiling of the approach: it uses its own
socket (no request ids from the client's file channel, no LinkStats, no cancellation check), so a
real implementation could only be slower.
"""

from __future__ import annotations

import argparse
import asyncio
import statistics
import tempfile
import time
from pathlib import Path

from hses_tui.client import ClientConfig, HSESClient, Permissions

from ..b4_files import LockStep
from ..common import LOOPBACK, SimProcess
from ..simproc import BIG_FILE, big_file


def main() -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.experiments.threaded_files")
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    big = big_file()
    walls: dict[str, list[float]] = {}
    with SimProcess(config={"motion": False}, files=True) as sim, tempfile.TemporaryDirectory() as tmp:
        robot_port, file_port = sim.addresses[0]
        up = Path(tmp) / "UPBIG.BIN"
        up.write_bytes(big)
        base, worker = LockStep(file_port), LockStep(file_port)

        async def measure() -> None:
            client = HSESClient(ClientConfig(LOOPBACK, robot_port=robot_port, file_port=file_port),
                                Permissions(writes=True))
            async with client:
                worker.sock.settimeout(client.config.file_timeout)  # the per-block timeout
                await client.read_file("HOME.JBI")
                for _ in range(args.repeats):
                    for what, variant in (
                        ("download", (("loop", lambda: base.download(BIG_FILE)),
                                      ("client", lambda: client.read_file(BIG_FILE)),
                                      ("thread", lambda: asyncio.to_thread(worker.download, BIG_FILE)))),
                        ("upload", (("loop", lambda: base.upload("BASEBIG.BIN", up.read_bytes())),
                                    ("client", lambda: client.upload(up)),
                                    ("thread", lambda: asyncio.to_thread(
                                        lambda: worker.upload("THRBIG.BIN", up.read_bytes()))))),
                    ):
                        for name, fn in variant:
                            t0 = time.perf_counter()
                            result = fn()
                            if asyncio.iscoroutine(result) or isinstance(result, asyncio.Future):
                                result = await result
                            walls.setdefault(f"{what} {name}", []).append(time.perf_counter() - t0)
                            if what == "download":
                                assert result == big

        try:
            asyncio.run(measure())
        finally:
            base.close()
            worker.close()
    for what in ("download", "upload"):
        loop = statistics.median(walls[f"{what} loop"])
        for name in ("loop", "client", "thread"):
            wall = statistics.median(walls[f"{what} {name}"])
            print(f"{what} 1 MiB {name:7s} {len(big) / wall / 1e6:6.2f} MB/s  {loop / wall:5.2f}x of the loop")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
