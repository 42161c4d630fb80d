"""Client instructions per small file (callgrind), the asyncio client and the blocking driver.

    python -m bench.experiments.cg_transfers [TREE ...] [--modes dl,up,bdl,bup] [--scale 50]

One benchmark simulator (bench.simproc, its own process: not counted); for each tree (default:
this one) and mode, the client runs 50 and then 250 small job files after a warm-up under
``valgrind --tool=callgrind`` (PYTHONHASHSEED=0), and the difference over 200 files is the
figure: start-up and imports cancel out. Modes: ``dl`` / ``up`` the asyncio client's
``read_file`` / ``upload``, ``bdl`` / ``bup`` the blocking driver's, ``ydl`` / ``yup`` the peer's
(yrcom 0.3.1's ``read_file`` / ``write_file``, the source read with ``read_bytes`` as bench 4
does; run it with this tree only).

``--scale``: valgrind runs the client about 50 times slower than natively, so the file port's
follow (transport.Port._follow: a 0.5 ms wait, a 2 ms budget) would cover about one file where
it covers 20-30 natively; its two bounds are multiplied by this factor so that the follow ends
as often per file as it does at full speed (1: the bounds as they are).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from bench.common import ROOT, SimProcess

CLIENT = r'''
import asyncio, json, os, sys, tempfile
from pathlib import Path
robot, files, mode, count, out, scale = (int(sys.argv[1]), int(sys.argv[2]), sys.argv[3],
                                         int(sys.argv[4]), sys.argv[5], float(sys.argv[6]))
sys.path.insert(1, sys.argv[7])  # this tree's bench: the same job files for every tree
from bench.simproc import small_job
from hses_tui.client import ClientConfig, HSESClient, Permissions, transport
transport._FOLLOW_BUDGET_S *= scale
transport._FOLLOW_WAIT_S *= scale
small = {f"J{n:04d}.JBI": small_job(n) for n in range(200)}
names = [f"J{n % 200:04d}.JBI" for n in range(count)]
folder = Path(tempfile.mkdtemp(prefix="cg-"))
for name, data in small.items():
    (folder / ("U" + name[1:])).write_bytes(data)
config = ClientConfig("127.0.0.1", robot_port=robot, file_port=files)
if mode.startswith("y"):  # the peer, yrcom 0.3.1, as bench 4 runs it (its success path)
    import yrcom
    peer = yrcom.HsesFileClient("127.0.0.1", port=files, timeout=2.0)
    peer.open()
    for name in names[:20]:
        peer.read_file(name)
        peer.write_file("A" + name[1:], (folder / ("U" + name[1:])).read_bytes())
    for name in names:
        if mode == "ydl":
            assert peer.read_file(name) == small[name]
        else:
            peer.write_file("A" + name[1:], (folder / ("U" + name[1:])).read_bytes())
    peer.close()
    missed = 0
elif mode.startswith("b"):
    from hses_tui.client.blocking import BlockingClient, run
    with BlockingClient(config, Permissions(writes=True)) as client:
        for name in names[:20]:
            run(client.read_file(name))
            run(client.upload(folder / ("U" + name[1:]), "A" + name[1:]))
        for name in names:
            if mode == "bdl":
                assert run(client.read_file(name)) == small[name]
            else:
                run(client.upload(folder / ("U" + name[1:]), "A" + name[1:]))
    missed = 0
else:
    async def main():
        client = HSESClient(config, Permissions(writes=True))
        async with client:
            for name in names[:20]:
                await client.read_file(name)
                await client.upload(folder / ("U" + name[1:]), "A" + name[1:])
            before = sum(port.missed for port in client._file.ports)
            for name in names:
                if mode == "dl":
                    assert await client.read_file(name) == small[name]
                else:
                    await client.upload(folder / ("U" + name[1:]), "A" + name[1:])
            return sum(port.missed for port in client._file.ports) - before
    missed = asyncio.run(main())
json.dump({"missed": missed}, open(out, "w"))
'''


def instructions(tree: Path, robot: int, files: int, mode: str, count: int,
                 scale: float) -> tuple[int, dict]:
    with tempfile.TemporaryDirectory() as tmp:
        out, stats = Path(tmp) / "callgrind.out", Path(tmp) / "stats.json"
        done = subprocess.run(
            ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", sys.executable, "-c",
             CLIENT, str(robot), str(files), mode, str(count), str(stats), str(scale), str(ROOT)],
            cwd=tree, capture_output=True, text=True, env=dict(os.environ, PYTHONHASHSEED="0"))
        found = re.search(r"Collected : (\d+)", done.stderr)
        if done.returncode or not found:
            raise RuntimeError(f"{tree} {mode}: {done.stderr[-2000:]}")
        return int(found.group(1)), json.loads(stats.read_text())


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("trees", nargs="*", type=Path, default=[ROOT])
    parser.add_argument("--modes", default="dl,up,bdl,bup")
    parser.add_argument("--scale", type=float, default=50.0)
    args = parser.parse_args()
    with SimProcess(config={"motion": False}, files=True) as sim:
        robot, files = sim.addresses[0]
        for tree in args.trees:
            for mode in args.modes.split(","):
                few, _ = instructions(tree, robot, files, mode, 50, args.scale)
                many, stats = instructions(tree, robot, files, mode, 250, args.scale)
                print(f"{tree} {mode}: {(many - few) / 200 / 1000:.1f}K instructions per file "
                      f"(follow waits that saw nothing: {stats['missed']})", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
