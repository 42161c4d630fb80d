"""Benchmark 10, what the late-duplicate defence costs (issue 9 item 1).

The client before the defence (ids 1..255 in turn, an answered id unused for 0.1 s, one local
port) and the client with it (ids least recently used first and held 12 s, a pool of local ports,
the answer-fit check), each in its own process, take turns against the same simulator process:
``await client.read_status()`` one after the other (max_in_flight=1). The "before" code is the
package as it was at commit ``BEFORE`` (``git archive`` into a temporary folder), so both run in
the same minutes on the same machine.

Two pairs: the default configuration of each over whole cycles of its pacing (the old one: 255
ids per 0.1 s; the new one: 255 ids x 64 ports per 12 s, i.e. a burst of 16,320 at full speed,
then a wait), and both at full speed (``id_reuse_age=0``: no pacing), where the CPU per request
shows the bookkeeping itself. Goals: the default client >= 1,000 requests/s, and
CPU per request at full speed within 1.1x of before.
"""

from __future__ import annotations

import io
import json
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

from hses_tui.client.transport import LAST_ID, MAX_PORTS

from .common import ROOT, Row, SimProcess

NAME = "10 late-duplicate defence"
BEFORE = "49f874943ae3"  # e62e06b^, the last commit before the defence

_CHILD = r"""
import asyncio, json, resource, sys, time
from hses_tui.client import ClientConfig, HSESClient

def cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime

async def main(port, file_port, count, warmup, config):
    client = HSESClient(ClientConfig("127.0.0.1", robot_port=port, file_port=file_port, timeout=1.0, **config))
    async with client:
        for _ in range(warmup):
            await client.read_status()
        c0, t0 = cpu(), time.perf_counter()
        for _ in range(count):
            await client.read_status()
        wall, used = time.perf_counter() - t0, cpu() - c0
        ports = len(getattr(client._robot, "ports", [0]))
    print(json.dumps({"done": count, "wall": wall, "cpu": used, "ports": ports}))

port, file_port, count, warmup, config = sys.argv[1:]
asyncio.run(main(int(port), int(file_port), int(count), int(warmup), json.loads(config)))
"""


def _before_tree(folder: Path) -> Path:
    """The ``hses_tui`` package of commit BEFORE, unpacked into ``folder``."""
    archive = subprocess.run(["git", "archive", BEFORE, "hses_tui"], cwd=ROOT, check=True,
                             capture_output=True, timeout=60).stdout
    with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
        tar.extractall(folder, filter="data")
    return folder


def _child(root: Path, port: int, file_port: int, count: int, config: dict,
           warmup: int = 50) -> dict:
    env = dict(os.environ, PYTHONPATH=str(root))
    out = subprocess.run([sys.executable, "-c", _CHILD, str(port), str(file_port), str(count),
                          str(warmup), json.dumps(config)], cwd=root, env=env, check=True,
                         capture_output=True, text=True, timeout=600)
    return json.loads(out.stdout.strip().splitlines()[-1])


def run(quick: bool = False, smoke: bool = False) -> list[Row]:
    count = 300 if smoke else 2_000 if quick else 6_000
    rounds = 1 if smoke else 3
    # The default pair over whole cycles of its pacing: the new client lets 64 x 255 requests
    # through at full speed, then waits for the first of them to age (12 s): after one such
    # burst, one more is exactly one cycle. The old one: 255 per 0.1 s.
    cycle = 300 if smoke else MAX_PORTS * LAST_ID
    runs: dict[str, list[dict]] = {"old": [], "new": [], "old_free": [], "new_free": []}
    with tempfile.TemporaryDirectory(prefix="hses-before-") as tmp, \
            SimProcess(config={"motion": False}) as sim:
        before = _before_tree(Path(tmp))
        port, file_port = sim.addresses[0]
        for _ in range(rounds):  # taking turns: a burst of other load hits one round of each
            # The default pair in its steady state: first every id of every port used once
            # (the new client's pool lets a burst of 64 x 255 requests through unpaced).
            runs["old"].append(_child(before, port, file_port, cycle, {}, warmup=LAST_ID))
            runs["new"].append(_child(ROOT, port, file_port, cycle, {}, warmup=cycle))
            runs["old_free"].append(_child(before, port, file_port, count, {"id_reuse_age": 0.0}))
            runs["new_free"].append(_child(ROOT, port, file_port, count, {"id_reuse_age": 0.0}))

    def rate(name: str) -> float:
        return statistics.median(r["done"] / r["wall"] for r in runs[name])

    def us(name: str) -> float:
        return statistics.median(r["cpu"] / r["done"] * 1e6 for r in runs[name])

    new_rate = rate("new")
    return [
        Row(NAME, "requests per second, default client", new_rate, "req/s", rate("old"),
            "before the defence (paced 255 per 0.1 s)", ">= 1,000 req/s", new_rate >= 1000,
            {"requests_each": cycle, "rounds": rounds, "burst_at_full_speed": MAX_PORTS * LAST_ID,
             "robot_ports_used": max(r["ports"] for r in runs["new"])}),
        Row(NAME, "client CPU per request, default client", us("new"), "us", us("old"),
            "before the defence"),
        Row(NAME, "client CPU per request, full speed (id_reuse_age=0)", us("new_free"), "us",
            us("old_free"), "before the defence", "<= 1.1x", us("new_free") <= 1.1 * us("old_free"),
            {"requests_per_s": rate("new_free"), "before_requests_per_s": rate("old_free")}),
    ]
