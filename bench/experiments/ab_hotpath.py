"""Issue 14 (hotpath): client instructions per request with the socket stubbed, under callgrind
(the load does not move them): trees and yrcom 0.3.1 side by side.

    git worktree add /tmp/hp-before <commit>     # read-only
    python -m bench.experiments.ab_hotpath /tmp/hp-before [--what status,snapshot,plural]

Each figure is (instructions of N2 calls - those of N1 calls) / (N2 - N1), in a fresh process
whose ``hses_tui`` is the tree's (PYTHONPATH), the socket replaced by stub_issue14.py's answerer
(its own work, about a tenth of a status read, is on every side), PYTHONHASHSEED=0. Repeats of
one figure differ by about 1 %. Needs valgrind.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve()
ROOT = HERE.parents[2]
CALLS = {"status": (2000, 6000), "snapshot": (500, 1500), "plural": (2000, 6000)}


def _one(what: str, n: int) -> None:
    """The measured process: ``what`` n times after a warm-up, on the stub."""
    source = (HERE.parent / "stub_issue14.py").read_text().replace("\nmain()\n", "\n")
    stub: dict = {"__name__": "stub"}
    exec(compile(source, "stub_issue14", "exec"), stub)
    from hses_tui import protocol as P

    if what.startswith("yrcom-"):
        import yrcom
        from yrcom import hses_client as Y

        client = yrcom.HsesClient("127.0.0.1", port=10040, timeout=1.0)
        client._sock = stub["FakeSock"](("127.0.0.1", 10040))
        reqs = [(Y._CMD_STATUS, 1, 0, 1, b""), (Y._CMD_JOB, 1, 0, 1, b""),
                (Y._CMD_POSITION, 1, 0, 1, b""), (Y._CMD_POSITION, 101, 0, 1, b""),
                (Y._CMD_ALARM, 1, 0, 1, b""), (Y._CMD_TORQUE, 1, 0, 1, b"")]
        decoders = [Y._decode_status, Y._decode_job, Y._decode_position, Y._decode_position,
                    Y._decode_alarm, lambda d: Y._decode_axis_int32(d, "torque")]
        fn = {"yrcom-status": client.read_status,
              "yrcom-snapshot": lambda: [f(r.data) for f, r in zip(decoders, client._tx_multi(reqs))],
              "yrcom-plural": lambda: client.read_b_vars(0, 100)}[what]
    else:
        client, run = stub["ours"]()
        ops = [P.read_status(), P.read_job(), P.read_position("R1", False),
               P.read_position("R1", True), P.read_alarm(1), P.read_torque("R1")]
        fn = {"status": lambda: run(client.read_status()),
              "snapshot": lambda: run(client.gather(ops)),
              "plural": lambda: run(client.read_range("B", 0, 100))}[what]
    for _ in range(300 + n):
        fn()


def instructions(tree: Path, what: str) -> float:
    counts = []
    n1, n2 = CALLS[what.removeprefix("yrcom-")]
    for n in (n1, n2):
        env = dict(os.environ, PYTHONPATH=str(tree), PYTHONHASHSEED="0")
        done = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null",
                               sys.executable, str(HERE), "--one", what, str(n)],
                              env=env, capture_output=True, text=True, cwd="/tmp", timeout=900)
        found = re.search(r"Collected : (\d+)", done.stderr)
        if done.returncode or not found:
            raise RuntimeError(f"{what} in {tree}: {done.stderr[-800:]}")
        counts.append(int(found.group(1)))
    return (counts[1] - counts[0]) / (n2 - n1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", nargs="?", type=Path)
    parser.add_argument("--what", default="status,snapshot,plural")
    parser.add_argument("--one", nargs=2, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        _one(args.one[0], int(args.one[1]))
        return
    trees = ([("before", args.before.resolve())] if args.before else []) + [("after", ROOT)]
    print("| per call (instructions) | " + " | ".join(name for name, _ in trees) + " | yrcom 0.3.1 |")
    print("|---" * (len(trees) + 2) + "|")
    for what in args.what.split(","):
        ours = [instructions(tree, what) for _, tree in trees]
        peer = instructions(ROOT, "yrcom-" + what)
        cells = " | ".join(f"{v / 1000:.1f}K ({v / peer:.2f}x)" for v in ours)
        print(f"| {what} | {cells} | {peer / 1000:.1f}K |")


if __name__ == "__main__":
    main()
