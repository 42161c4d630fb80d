"""A benchmark simulator process: ``python -m bench.simproc --count N --config JSON --faults JSON``.

``hses-tui sim`` cannot set table sizes or seed benchmark files, so the benchmarks start this
instead. It binds every simulator to 127.0.0.1 on free ports, prints one
``listening robot=H:P file=H:F`` line per simulator and then ``ready``, and stops when its stdin
closes, on SIGTERM, or after ``--max-seconds`` (every benchmark process is bounded in time).
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import signal
import sys

from hses_tui.sim import Faults, SimConfig, Simulator, serve

LOOPBACK = "127.0.0.1"
BIG_FILE = "BIG.BIN"
SMALL_JOBS = 200


def small_job(n: int) -> bytes:
    """A small valid INFORM job (/JOB, NOP, END: the simulator validates loaded .JBI files)."""
    name = f"J{n:04d}"
    lines = ["/JOB", f"//NAME {name}", "//POS", "///NPOS 0,0,0,0,0,0", "//INST", "///DATE 2024/05/14 08:30",
             "///ATTR SC,RW", "///GROUP1 RB1", "NOP"]
    lines += [f"TIMER T=0.{n % 100:02d}" for _ in range(10)]
    lines.append("END")
    return ("\r\n".join(lines) + "\r\n").encode("ascii")


def big_file(size: int = 1 << 20) -> bytes:
    """Deterministic incompressible-looking bytes (no RNG state shared with the simulator)."""
    import hashlib

    out = bytearray()
    counter = 0
    while len(out) < size:
        out += hashlib.sha256(counter.to_bytes(8, "little")).digest()
        counter += 1
    return bytes(out[:size])


def seed_bench_files(sim: Simulator) -> None:
    sim.state.files.put(BIG_FILE, big_file())
    for kib in (64, 256):  # smaller 'big' files for a controller's service time (bench 4)
        sim.state.files.put(f"BIG{kib}.BIN", big_file(kib * 1024))
    for n in range(SMALL_JOBS):
        sim.state.files.put(f"J{n:04d}.JBI", small_job(n))


async def main(args: argparse.Namespace) -> int:
    config = SimConfig.demo_preset(**json.loads(args.config)) if args.demo else SimConfig(**json.loads(args.config))
    faults = json.loads(args.faults)
    servers = []
    try:
        for n in range(args.count):
            sim = Simulator(config)
            if args.files:
                seed_bench_files(sim)
            server = await serve(sim, LOOPBACK, 0, 0, Faults(**faults))
            servers.append(server)
            print(f"listening robot={LOOPBACK}:{server.robot_address[1]} file={LOOPBACK}:{server.file_address[1]}")
        print("ready", flush=True)
        loop = asyncio.get_running_loop()
        stop = asyncio.Event()
        for sig in (signal.SIGINT, signal.SIGTERM):
            loop.add_signal_handler(sig, stop.set)
        # EOF on stdin = the benchmark that started us is done (or died).
        loop.add_reader(sys.stdin.fileno(), lambda: stop.set() if not os.read(sys.stdin.fileno(), 4096) else None)
        try:
            await asyncio.wait_for(stop.wait(), args.max_seconds)
        except TimeoutError:
            print("simproc: --max-seconds reached, stopping", file=sys.stderr)
    finally:
        for server in servers:
            await server.close()
    return 0


def cli(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.simproc")
    parser.add_argument("--count", type=int, default=1, help="simulators to run (each on its own ports)")
    parser.add_argument("--config", default="{}", help="SimConfig fields as JSON")
    parser.add_argument("--faults", default="{}", help="Faults fields as JSON (service_ms, delay_ms, ...)")
    parser.add_argument("--demo", action="store_true", help="start from SimConfig.demo_preset (axes moving)")
    parser.add_argument("--files", action="store_true", help="seed BIG.BIN (1 MiB) and 200 small jobs")
    parser.add_argument("--max-seconds", type=float, default=900.0)
    return asyncio.run(main(parser.parse_args(argv)))


if __name__ == "__main__":
    sys.exit(cli())
