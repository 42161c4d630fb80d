"""Issue 14's before/after: an old checkout's client and this one's, taking turns, beside yrcom.

    git worktree add /tmp/hses-before <commit before the work>
    python -m bench.experiments.ab_issue14 /tmp/hses-before [--rounds 5] [--json]

Each measurement runs in a fresh process whose ``hses_tui`` is the old tree's or this tree's
(PYTHONPATH), against one benchmark simulator (bench.simproc, this tree); the contenders take
turns, ``rounds`` times, and every figure is a median with its min-max. Where the tree has the
blocking driver (hses_tui/client/blocking.py) it is what the tree's CLI and scripts use; the
asyncio client is measured in both trees too. yrcom 0.3.1 is the peer (``pip install .[bench]``).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench.common import ROOT, SimProcess, machine

# One measurement, printed as JSON; run with the tree's hses_tui first on sys.path.
WORKER = r'''
import json, struct, sys, time, timeit
what, robot, files, n = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
cpu = time.process_time
out = {}
def blocking():
    try:
        from hses_tui.client.blocking import BlockingClient, run
        return BlockingClient, run
    except ImportError:
        return None, None
from hses_tui import protocol as P
from hses_tui.client import ClientConfig, HSESClient, Permissions
import asyncio
cfg = dict(robot_port=robot, file_port=files, timeout=1.0, id_reuse_age=0.0)
if what == "peer-roundtrip":
    import yrcom
    c = yrcom.HsesClient("127.0.0.1", port=robot, timeout=1.0); c.open()
    for _ in range(50): c.read_status()
    t = cpu()
    for _ in range(n): c.read_status()
    out["us"] = (cpu() - t) / n * 1e6
elif what in ("roundtrip", "asyncio-roundtrip"):
    B, run = blocking()
    if what == "roundtrip" and B is not None:
        with B(ClientConfig("127.0.0.1", **cfg)) as c:
            for _ in range(50): run(c.read_status())
            t = cpu()
            for _ in range(n): run(c.read_status())
            out["us"] = (cpu() - t) / n * 1e6
            out["driver"] = "blocking"
    else:
        async def go():
            async with HSESClient(ClientConfig("127.0.0.1", **cfg)) as c:
                for _ in range(50): await c.read_status()
                t = cpu()
                for _ in range(n): await c.read_status()
                return (cpu() - t) / n * 1e6
        out["us"] = asyncio.run(go())
        out["driver"] = "asyncio"
elif what == "plural-decode":
    op = P.read_plural(P.VarType.B, 0, 100)
    answer = P.AnswerPacket(P.Division.ROBOT, 7, op.service | 0x80,
                            data=struct.pack("<I100B", 100, *range(100))).encode()
    fn = lambda: op.result(P.decode_answer(answer))
    out["us"] = min(timeit.repeat(fn, number=n * 5, repeat=5, timer=cpu)) / (n * 5) * 1e6
elif what == "peer-plural-decode":
    from yrcom.hses_client import HsesClient as Y
    op = P.read_plural(P.VarType.B, 0, 100)
    answer = P.AnswerPacket(P.Division.ROBOT, 7, op.service | 0x80,
                            data=struct.pack("<I100B", 100, *range(100))).encode()
    fn = lambda: list(Y._parse_resp(answer).data[4:][:100])
    out["us"] = min(timeit.repeat(fn, number=n * 5, repeat=5, timer=cpu)) / (n * 5) * 1e6
elif what == "plural-read":
    B, run = blocking()
    if B is not None:
        with B(ClientConfig("127.0.0.1", **cfg)) as c:
            run(c.read_range("B", 0, 100))
            t = cpu()
            for _ in range(n): run(c.read_range("B", 0, 100))
            out["us"] = (cpu() - t) / n * 1e6
    else:
        async def go():
            async with HSESClient(ClientConfig("127.0.0.1", **cfg)) as c:
                await c.read_range("B", 0, 100)
                t = cpu()
                for _ in range(n): await c.read_range("B", 0, 100)
                return (cpu() - t) / n * 1e6
        out["us"] = asyncio.run(go())
elif what == "peer-plural-read":
    import yrcom
    c = yrcom.HsesClient("127.0.0.1", port=robot, timeout=1.0); c.open()
    c.read_b_vars(0, 100)
    t = cpu()
    for _ in range(n): c.read_b_vars(0, 100)
    out["us"] = (cpu() - t) / n * 1e6
elif what == "snapshot":
    ops = [P.read_status(), P.read_job(), P.read_position("R1", False), P.read_position("R1", True),
           P.read_alarm(1), P.read_torque("R1")]
    B, run = blocking()
    config = ClientConfig("127.0.0.1", max_in_flight=8, **cfg)
    if B is not None:
        with B(config) as c:
            run(c.gather(ops))
            t = cpu()
            for _ in range(n): run(c.gather(ops))
            out["us"] = (cpu() - t) / n * 1e6
    else:
        async def go():
            async with HSESClient(config) as c:
                await c.gather(ops)
                t = cpu()
                for _ in range(n): await c.gather(ops)
                return (cpu() - t) / n * 1e6
        out["us"] = asyncio.run(go())
elif what == "peer-snapshot":
    import yrcom
    from yrcom import hses_client as Y
    reqs = [(Y._CMD_STATUS, 1, 0, 1, b""), (Y._CMD_JOB, 1, 0, 1, b""), (Y._CMD_POSITION, 1, 0, 1, b""),
            (Y._CMD_POSITION, 101, 0, 1, b""), (Y._CMD_ALARM, 1, 0, 1, b""), (Y._CMD_TORQUE, 1, 0, 1, b"")]
    dec = [Y._decode_status, Y._decode_job, Y._decode_position, Y._decode_position, Y._decode_alarm,
           lambda d: Y._decode_axis_int32(d, "torque")]
    c = yrcom.HsesClient("127.0.0.1", port=robot, timeout=1.0); c.open()
    def snap():
        return [f(r.data) for f, r in zip(dec, c._tx_multi(reqs))]
    snap()
    t = cpu()
    for _ in range(n): snap()
    out["us"] = (cpu() - t) / n * 1e6
elif what in ("files", "peer-files"):
    names = [f"J{k:04d}.JBI" for k in range(200)]
    big = "BIG.BIN"
    import tempfile, pathlib
    folder = pathlib.Path(tempfile.mkdtemp())
    if what == "peer-files":
        import yrcom
        c = yrcom.HsesFileClient("127.0.0.1", port=files, timeout=2.0); c.open()
        data = c.read_file(big)
        small = {nm: c.read_file(nm) for nm in names}
        t = time.perf_counter(); c.read_file(big); out["down_big_s"] = time.perf_counter() - t
        t = time.perf_counter()
        for nm in names: c.read_file(nm)
        out["down_small_s"] = time.perf_counter() - t
        t = time.perf_counter(); c.write_file("ABBIG.BIN", data); out["up_big_s"] = time.perf_counter() - t
        t = time.perf_counter()
        for nm in names: c.write_file("A" + nm[1:], small[nm])
        out["up_small_s"] = time.perf_counter() - t
    else:
        B, run = blocking()
        perms = Permissions(writes=True)
        config = ClientConfig("127.0.0.1", robot_port=robot, file_port=files)
        async def agen(c):
            data = await c.read_file(big)
            small = {nm: await c.read_file(nm) for nm in names}
            (folder / "ABBIG.BIN").write_bytes(data)
            for nm in names: (folder / ("A" + nm[1:])).write_bytes(small[nm])
            t = time.perf_counter(); await c.read_file(big); out["down_big_s"] = time.perf_counter() - t
            t = time.perf_counter()
            for nm in names: await c.read_file(nm)
            out["down_small_s"] = time.perf_counter() - t
            t = time.perf_counter(); await c.upload(folder / "ABBIG.BIN"); out["up_big_s"] = time.perf_counter() - t
            t = time.perf_counter()
            for nm in names: await c.upload(folder / ("A" + nm[1:]))
            out["up_small_s"] = time.perf_counter() - t
        if B is not None:
            with B(config, perms) as c:
                run(agen(c))
        else:
            async def go():
                async with HSESClient(config, perms) as c:
                    await agen(c)
            asyncio.run(go())
print(json.dumps(out))
'''


def measure(tree: Path, what: str, robot: int, files: int, n: int) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree))
    done = subprocess.run([sys.executable, "-c", WORKER, what, str(robot), str(files), str(n)], cwd=tree,
                          env=env, capture_output=True, text=True, timeout=600)
    if done.returncode != 0:
        raise RuntimeError(f"{what} in {tree}: {done.stderr[-1500:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def startup(tree: Path | None, robot: int, files: int, cache: str) -> float:
    if tree is None:  # the peer: a one-shot yrcom script
        argv = [sys.executable, "-c", "import json, yrcom\n"
                f"c = yrcom.HsesClient('127.0.0.1', port={robot}, timeout=0.5)\nc.open()\n"
                "print(json.dumps(c.read_status(), indent=2))\nc.close()\n"]
        cwd, env = ROOT, dict(os.environ)
    else:
        argv = [sys.executable, "-m", "hses_tui", "status", "--json", "--host", "127.0.0.1", "--port",
                str(robot), "--file-port", str(files)]
        cwd, env = tree, dict(os.environ, PYTHONPATH=str(tree))
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["PYTHONPYCACHEPREFIX"] = cache  # compiled, as an installed package is
    t0 = time.perf_counter()
    done = subprocess.run(argv, cwd=cwd, env=env, capture_output=True, timeout=60)
    if done.returncode != 0:
        raise RuntimeError(done.stderr.decode(errors="replace")[-800:])
    return time.perf_counter() - t0


def main() -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.experiments.ab_issue14")
    parser.add_argument("old", type=Path, help="a checkout of the commit before the work")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    new = ROOT
    samples: dict[str, list[float]] = {}

    def add(key: str, value: float) -> None:
        samples.setdefault(key, []).append(value)

    with SimProcess(config={"motion": False}, files=True) as sim, \
            tempfile.TemporaryDirectory(prefix="ab-pyc-") as cache:
        robot, files = sim.addresses[0]
        for tree in (args.old, new):  # fill the bytecode caches once
            startup(tree, robot, files, cache)
        startup(None, robot, files, cache)
        for r in range(args.rounds):
            print(f"round {r + 1}/{args.rounds}", file=sys.stderr, flush=True)
            for label, tree in (("old", args.old), ("new", new)):
                add(f"{label} roundtrip", measure(tree, "roundtrip", robot, files, 3000)["us"])
                add(f"{label} asyncio roundtrip", measure(tree, "asyncio-roundtrip", robot, files, 3000)["us"])
                add(f"{label} plural decode", measure(tree, "plural-decode", robot, files, 4000)["us"])
                add(f"{label} plural read", measure(tree, "plural-read", robot, files, 1500)["us"])
                add(f"{label} snapshot", measure(tree, "snapshot", robot, files, 500)["us"])
                for k, v in measure(tree, "files", robot, files, 0).items():
                    add(f"{label} {k}", v)
                add(f"{label} status --json", startup(tree, robot, files, cache))
            add("peer roundtrip", measure(new, "peer-roundtrip", robot, files, 3000)["us"])
            add("peer plural decode", measure(new, "peer-plural-decode", robot, files, 4000)["us"])
            add("peer plural read", measure(new, "peer-plural-read", robot, files, 1500)["us"])
            add("peer snapshot", measure(new, "peer-snapshot", robot, files, 500)["us"])
            for k, v in measure(new, "peer-files", robot, files, 0).items():
                add(f"peer {k}", v)
            add("peer status --json", startup(None, robot, files, cache))
    summary = {k: {"median": statistics.median(v), "min": min(v), "max": max(v)} for k, v in samples.items()}
    if args.json:
        json.dump({"machine": machine(), "load": os.getloadavg(), "summary": summary}, sys.stdout, indent=2)
        print()
        return 0
    info = machine()
    print(f"Machine: {info['nproc']} CPUs, {info['cpu_model']}, Python {info['python']}; {info['date_utc']}; "
          f"load {os.getloadavg()[0]:.2f}")
    for k in sorted(summary):
        s = summary[k]
        print(f"{k:32s} {s['median']:10.4g}  ({s['min']:.4g}-{s['max']:.4g})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
