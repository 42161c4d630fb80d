"""Benchmark 4's before/after: an old checkout's file transfers and this one's, taking turns.

    git worktree add /tmp/hses-xfer-before <commit before the work>
    python -m bench.experiments.ab_transfers /tmp/hses-xfer-before [--rounds 7] [--service-ms 15]

One benchmark simulator (bench.simproc, this tree: the same for every contender) and one worker
process per contender family, each importing its own tree's ``hses_tui`` (the tree first on
``sys.path``): the old tree's and this tree's clients (blocking driver and asyncio client), and
the lock-step socket loop with yrcom 0.3.1 (``pip install .[bench]``). Every round runs every
case once per contender, the contenders' order turning each round; the figures are wall-time
medians with their min-max. Every downloaded byte is compared with what the simulator holds.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

from bench.common import ROOT, SimProcess, machine

# A worker: reads "<contender> <case>" lines, runs the case once, answers with its wall time.
WORKER = r'''
import asyncio, json, sys, tempfile, time
from pathlib import Path
robot, files, family, small_count = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3], int(sys.argv[4])
import hses_tui  # the tree's (first on sys.path): its submodules come from there too
sys.path.insert(0, sys.argv[5])  # this tree's bench: the same data and loop for every tree
from bench.simproc import BIG_FILE, big_file, small_job
big = big_file(int(sys.argv[6]))
big_name = sys.argv[7]
small = {f"J{n:04d}.JBI": small_job(n) for n in range(small_count)}
folder = Path(tempfile.mkdtemp(prefix="ab-xfer-"))
(folder / "UPBIG.BIN").write_bytes(big)
for name, data in small.items():
    (folder / ("U" + name[1:])).write_bytes(data)
cases = {}
if family == "clients":
    from hses_tui.client import ClientConfig, HSESClient, Permissions
    from hses_tui.client.blocking import BlockingClient, run
    config = ClientConfig("127.0.0.1", robot_port=robot, file_port=files)
    blk = BlockingClient(config, Permissions(writes=True)); blk.__enter__()
    loop = asyncio.new_event_loop()
    aio = HSESClient(config, Permissions(writes=True)); loop.run_until_complete(aio.open())
    def blk_dl_big(): assert run(blk.read_file(big_name)) == big
    def blk_dl_small():
        for name, data in small.items(): assert run(blk.read_file(name)) == data
    def blk_up_big(): run(blk.upload(folder / "UPBIG.BIN", "KBIG.BIN"))
    def blk_up_small():
        for name in small: run(blk.upload(folder / ("U" + name[1:]), "K" + name[1:]))
    async def a_dl_small():
        for name, data in small.items(): assert await aio.read_file(name) == data
    async def a_up_small():
        for name in small: await aio.upload(folder / ("U" + name[1:]), "A" + name[1:])
    async def a_dl_big(): assert await aio.read_file(big_name) == big
    cases = {("blocking", "dl_big"): blk_dl_big, ("blocking", "dl_small"): blk_dl_small,
             ("blocking", "up_big"): blk_up_big, ("blocking", "up_small"): blk_up_small,
             ("asyncio", "dl_big"): lambda: loop.run_until_complete(a_dl_big()),
             ("asyncio", "dl_small"): lambda: loop.run_until_complete(a_dl_small()),
             ("asyncio", "up_big"): lambda: loop.run_until_complete(aio.upload(folder / "UPBIG.BIN", "ABIG.BIN")),
             ("asyncio", "up_small"): lambda: loop.run_until_complete(a_up_small())}
else:
    from bench.b4_files import LockStep
    import yrcom
    ls = LockStep(files)
    peer = yrcom.HsesFileClient("127.0.0.1", port=files, timeout=2.0); peer.open()
    def ls_dl_small():
        for name, data in small.items(): assert ls.download(name) == data
    def ls_up_small():
        for name in small: ls.upload("B" + name[1:], (folder / ("U" + name[1:])).read_bytes())
    def p_dl_small():
        for name, data in small.items(): assert peer.read_file(name) == data
    def p_up_small():
        for name in small: peer.write_file("P" + name[1:], (folder / ("U" + name[1:])).read_bytes())
    def ls_dl_big(): assert ls.download(big_name) == big
    def p_dl_big(): assert peer.read_file(big_name) == big
    cases = {("loop", "dl_big"): ls_dl_big, ("loop", "dl_small"): ls_dl_small,
             ("loop", "up_big"): lambda: ls.upload("BBIG.BIN", (folder / "UPBIG.BIN").read_bytes()),
             ("loop", "up_small"): ls_up_small,
             ("yrcom", "dl_big"): p_dl_big, ("yrcom", "dl_small"): p_dl_small,
             ("yrcom", "up_big"): lambda: peer.write_file("PBIG.BIN", (folder / "UPBIG.BIN").read_bytes()),
             ("yrcom", "up_small"): p_up_small}
print(hses_tui.__file__, file=sys.stderr)
print("ready", flush=True)
for line in sys.stdin:
    who, case = line.split()
    fn = cases[(who, case)]
    t0 = time.perf_counter()
    fn()
    print(json.dumps({"seconds": time.perf_counter() - t0}), flush=True)
'''

CASES = ("dl_big", "dl_small", "up_big", "up_small")


class Worker:
    def __init__(self, tree: Path, family: str, robot: int, files: int, small: int, big: int,
                 big_name: str) -> None:
        self.proc = subprocess.Popen(
            [sys.executable, "-c", WORKER, str(robot), str(files), family, str(small), str(ROOT),
             str(big), big_name], cwd=tree, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        line = self.proc.stdout.readline()
        if line.strip() != "ready":
            raise RuntimeError(f"worker for {tree} ({family}) did not start: {line!r}")

    def time(self, who: str, case: str) -> float:
        self.proc.stdin.write(f"{who} {case}\n")
        self.proc.stdin.flush()
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError(f"worker died during {who} {case}")
        return json.loads(line)["seconds"]

    def close(self) -> None:
        self.proc.stdin.close()
        self.proc.wait(30)


def main() -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.experiments.ab_transfers")
    parser.add_argument("old_tree", type=Path)
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--service-ms", type=float, default=0.0)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    served = args.service_ms > 0
    small, big = (50, 64 * 1024) if served else (200, 1 << 20)
    big_name = "BIG64.BIN" if served else "BIG.BIN"
    faults = {"service_ms": args.service_ms} if served else {}
    samples: dict[str, list[float]] = {}
    with SimProcess(config={"motion": False}, faults=faults, files=True, max_seconds=3600) as sim:
        robot, files = sim.addresses[0]
        workers = {"old": Worker(args.old_tree, "clients", robot, files, small, big, big_name),
                   "new": Worker(ROOT, "clients", robot, files, small, big, big_name),
                   "ref": Worker(ROOT, "reference", robot, files, small, big, big_name)}
        contenders = [("old", "blocking"), ("new", "blocking"), ("old", "asyncio"),
                      ("new", "asyncio"), ("ref", "loop"), ("ref", "yrcom")]
        try:
            for round_ in range(args.rounds):
                for case in CASES:
                    shift = round_ % len(contenders)
                    for tree, who in contenders[shift:] + contenders[:shift]:
                        key = f"{who} {case}" if tree == "ref" else f"{tree} {who} {case}"
                        samples.setdefault(key, []).append(workers[tree].time(who, case))
                print(f"round {round_ + 1}/{args.rounds} done", file=sys.stderr, flush=True)
        finally:
            for worker in workers.values():
                worker.close()
    medians = {k: statistics.median(v) for k, v in samples.items()}
    if args.json:
        json.dump({"machine": machine(), "samples": samples, "medians": medians}, sys.stdout, indent=2)
        return 0
    label = {"dl_big": f"download {big // 1024} KiB", "dl_small": f"download {small} job files",
             "up_big": f"upload {big // 1024} KiB", "up_small": f"upload {small} job files"}
    info = machine()
    print(f"{info['nproc']} CPUs, {info['cpu_model']}, {info['date_utc']}; {args.rounds} rounds"
          f"{f', {args.service_ms:g} ms service' if served else ''}; wall seconds, median (min-max)\n")
    print("| case | before, blocking | after, blocking | before, asyncio | after, asyncio | "
          "lock-step loop | yrcom 0.3.1 | after blocking / loop | after blocking / yrcom | "
          "after asyncio / yrcom (before) |")
    print("|---|---|---|---|---|---|---|---|---|---|")

    def cell(key: str) -> str:
        v = samples[key]
        return f"{medians[key]:.4g} ({min(v):.3g}-{max(v):.3g})"

    for case in CASES:
        new = medians[f"new blocking {case}"]
        # Ratios of speed (MB/s): the other's time over ours; >= 1 is as fast or faster.
        print(f"| {label[case]} | {cell(f'old blocking {case}')} | {cell(f'new blocking {case}')} | "
              f"{cell(f'old asyncio {case}')} | {cell(f'new asyncio {case}')} | "
              f"{cell(f'loop {case}')} | {cell(f'yrcom {case}')} | "
              f"{medians[f'loop {case}'] / new:.2f}x | {medians[f'yrcom {case}'] / new:.2f}x | "
              f"{medians[f'yrcom {case}'] / medians[f'new asyncio {case}']:.2f}x "
              f"({medians[f'yrcom {case}'] / medians[f'old asyncio {case}']:.2f}x) |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
