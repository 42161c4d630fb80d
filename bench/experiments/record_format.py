"""``python -m bench.experiments.record_format``: the recording format chosen by measurement.

Rounds are read at 10 Hz from a moving demo cell (in-process simulator) for ``--seconds``
(default 20), kept in memory, then written again and again with the same change detection
(record/recorder.py) into each candidate, flushing every 2 s like the recorder does:

- gzip'd JSON lines (record/writer.py, the format in use): one member per snapshot, sync flush
  + fsync every 2 s;
- SQLite (standard library) in WAL mode, one row per record (time, snapshot flag, JSON text),
  a commit every 2 s (synchronous=NORMAL: durable up to the last checkpointed commit);
- the same SQLite rows with each JSON text zlib-compressed.

Printed per candidate: bytes per hour (extrapolated from the window), CPU per record to write,
and seconds to read the file back into a Recording-like list. Ratios against gzip in one run.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import sqlite3
import tempfile
import time
import zlib
from pathlib import Path

from hses_tui.client import ClientConfig, HSESClient
from hses_tui.record import Recorder, Recording, RecordingWriter, RoundReader, parse_targets
from hses_tui.sim import SimConfig, Simulator, serve


class SqliteWriter:
    """The writer interface Recorder needs, over SQLite in WAL mode."""

    def __init__(self, path: Path, header: dict, compress: bool, clock=time.monotonic) -> None:
        self.db = sqlite3.connect(path, isolation_level=None)
        self.db.execute("PRAGMA journal_mode=WAL")
        self.db.execute("PRAGMA synchronous=NORMAL")
        self.db.execute("CREATE TABLE rounds (t REAL, snap INTEGER, data BLOB)")
        self.compress, self.clock = compress, clock
        self.db.execute("BEGIN")
        self._put({"t": 0, **header}, False)
        self.next_flush = clock() + 2.0

    def _put(self, record: dict, snapshot: bool) -> None:
        text = json.dumps(record, ensure_ascii=False, separators=(",", ":")).encode()
        self.db.execute("INSERT INTO rounds VALUES (?, ?, ?)",
                        (record.get("t", 0), int(snapshot), zlib.compress(text) if self.compress else text))

    def write(self, record: dict, *, snapshot: bool = False) -> None:
        self._put(record, snapshot)
        if self.clock() >= self.next_flush:
            self.db.execute("COMMIT")
            self.db.execute("BEGIN")
            self.next_flush = self.clock() + 2.0

    def close(self, end: dict | None = None) -> None:
        if end:
            self._put(end, False)
        self.db.execute("COMMIT")
        self.db.execute("PRAGMA wal_checkpoint(TRUNCATE)")
        self.db.close()


async def collect(seconds: float) -> list[tuple[float, dict]]:
    sim = Simulator(SimConfig.demo_preset(motion=True))
    server = await serve(sim, "127.0.0.1", 0, 0)
    rounds = []
    try:
        async with HSESClient(ClientConfig("127.0.0.1", server.robot_address[1], server.file_address[1])) as client:
            reader = RoundReader(client, parse_targets(["D000", "B000-B003"]))
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                rounds.append((time.time(), await reader.read()))
                await asyncio.sleep(0.1)  # the 10 Hz pace of the recording (not synchronisation)
    finally:
        await server.close()
    return rounds


def write_all(rounds, make_writer) -> float:
    """CPU seconds to write every round (a virtual clock paces the 2 s flushes like the rounds)."""
    t_first = rounds[0][0]
    now = {"t": 0.0}
    writer = make_writer(lambda: now["t"])
    recorder = Recorder(writer, snapshot_s=10.0)
    cpu0 = time.process_time()
    for t, fields in rounds:
        now["t"] = t - t_first
        recorder.add(t, fields)
    recorder.close()
    return time.process_time() - cpu0


def main() -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.experiments.record_format")
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--repeat", type=int, default=3, help="writes per candidate (best CPU kept)")
    args = parser.parse_args()
    rounds = asyncio.run(collect(args.seconds))
    span = rounds[-1][0] - rounds[0][0]
    header = {"controller": "bench", "interval": 0.1}
    results = {}
    with tempfile.TemporaryDirectory() as folder:
        for name in ("gzip JSON lines", "SQLite WAL, JSON rows", "SQLite WAL, zlib rows"):
            cpus, size, read_s = [], 0, 0.0
            for n in range(args.repeat):
                path = Path(folder) / f"{len(results)}-{n}.rec"
                if name.startswith("gzip"):
                    make = lambda clock, p=path: RecordingWriter(p, header, clock=clock)
                else:
                    make = lambda clock, p=path, z=("zlib" in name): SqliteWriter(p, header, z, clock)
                cpus.append(write_all(rounds, make))
                size = sum(f.stat().st_size for f in Path(folder).glob(f"{path.name}*"))
                t0 = time.perf_counter()
                if name.startswith("gzip"):
                    count = len(Recording.open(path))
                else:
                    db = sqlite3.connect(path)
                    rows = db.execute("SELECT t, snap, data FROM rounds").fetchall()
                    count = len([json.loads(zlib.decompress(d) if "zlib" in name else d) for _, _, d in rows])
                    db.close()
                read_s = time.perf_counter() - t0
            results[name] = {"bytes_per_hour": size / span * 3600, "cpu_us_per_round": min(cpus) / len(rounds) * 1e6,
                             "read_s": read_s, "records": count}
    base = results["gzip JSON lines"]
    print(f"{len(rounds)} rounds in {span:.1f} s at 10 Hz, moving demo cell; machine shared (loaded)")
    print("| format | MB per hour | x gzip | CPU per round (write) | x gzip | read back |")
    print("|---|---|---|---|---|---|")
    for name, r in results.items():
        print(f"| {name} | {r['bytes_per_hour'] / 2**20:.2f} | {r['bytes_per_hour'] / base['bytes_per_hour']:.2f}x"
              f" | {r['cpu_us_per_round']:.0f} µs | {r['cpu_us_per_round'] / base['cpu_us_per_round']:.2f}x"
              f" | {r['read_s'] * 1000:.0f} ms |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
