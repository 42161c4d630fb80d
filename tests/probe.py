"""Where the suite's time goes, per test: a pytest plugin used only when asked (issue 14).

    .venv/bin/pytest -p tests.probe              # writes $HSES_PROBE_DIR (default /tmp/hses_probe)
    .venv/bin/python -m tests.probe [DIR]        # the tables: by clock wait, by CPU, by file, by kind

Per test (setup + call + teardown): the wall time, the worker's CPU (``process_time``) plus the
CPU of the subprocesses it waited for (``RUSAGE_CHILDREN``), and how many times the real app was
started (``App.run_test``). Wall minus CPU is the time the test waited on a clock (a timeout, a
paced simulator, a flush), or on the other workers when the cores are busy. One JSON line a
test, one file a worker.
"""

from __future__ import annotations

import json
import os
import resource
import sys
import time
from collections import defaultdict
from pathlib import Path
from typing import Any, Iterator

import pytest

DEFAULT_DIR = "/tmp/hses_probe"
_starts = [0]


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _count_app_starts() -> None:
    from textual.app import App

    original = App.run_test

    def run_test(self: Any, *args: Any, **kwargs: Any) -> Any:
        _starts[0] += 1
        return original(self, *args, **kwargs)

    App.run_test = run_test  # type: ignore[method-assign]


def pytest_configure(config: pytest.Config) -> None:
    folder = Path(os.environ.get("HSES_PROBE_DIR", DEFAULT_DIR))
    folder.mkdir(parents=True, exist_ok=True)
    worker = os.environ.get("PYTEST_XDIST_WORKER", "main")
    if worker == "main" and os.environ.get("PYTEST_XDIST_WORKER_COUNT") is None:
        # The controller of an xdist run writes nothing; a run without workers does.
        if getattr(config.option, "numprocesses", None) not in (None, 0, "0"):
            return
    config._probe_file = open(folder / f"{worker}.jsonl", "a", buffering=1)  # type: ignore[attr-defined]
    _count_app_starts()


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item: pytest.Item, nextitem: Any) -> Iterator[None]:
    out = getattr(item.config, "_probe_file", None)
    if out is None:
        yield
        return
    starts = _starts[0]
    t0, c0, k0 = time.perf_counter(), time.process_time(), _children_cpu()
    began = time.time()
    yield
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    children = _children_cpu() - k0
    obj = getattr(item, "obj", None)
    out.write(json.dumps({
        "id": item.nodeid, "wall": round(wall, 4), "cpu": round(cpu, 4), "children": round(children, 4),
        "app_starts": _starts[0] - starts, "began": round(began, 3),
        "snapshot": "snap_compare" in getattr(item, "fixturenames", ()),
        "hypothesis": bool(getattr(obj, "is_hypothesis_test", False)),
        "failed": any(r.failed for r in getattr(item, "_probe_reports", ())),
    }) + "\n")


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: Any) -> Iterator[None]:
    outcome = yield
    item.__dict__.setdefault("_probe_reports", []).append(outcome.get_result())


def kind(row: dict[str, Any]) -> str:
    path = row["id"].split("::")[0]
    name = path.rsplit("/", 1)[-1]
    if row["snapshot"]:
        return "snapshot"
    if name == "test_bench_smoke.py":
        return "benchmark smoke"
    if name.startswith("test_fault_"):
        return "fault short forms"
    if row["app_starts"] or path.startswith("tests/tui/"):
        return "pilot"
    if row["hypothesis"]:
        return "hypothesis"
    if name.startswith("test_cli_") or row["children"] > 0.05:
        return "CLI / subprocess"
    return "core"


def load(folder: Path) -> list[dict[str, Any]]:
    rows = []
    for file in sorted(folder.glob("*.jsonl")):
        for line in file.read_text().splitlines():
            row = json.loads(line)
            row["worker"] = file.stem
            row["all_cpu"] = row["cpu"] + row["children"]
            row["waited"] = max(0.0, row["wall"] - row["all_cpu"])
            rows.append(row)
    return rows


def report(folder: Path, top: int = 25) -> str:
    rows = load(folder)
    if not rows:
        return f"no probe files in {folder}"
    out = []
    wall = sum(r["wall"] for r in rows)
    cpu = sum(r["all_cpu"] for r in rows)
    out.append(f"{len(rows)} tests, {wall:.1f} worker-seconds, of which CPU {cpu:.1f} s "
               f"(children {sum(r['children'] for r in rows):.1f}), waited {wall - cpu:.1f} s, "
               f"app starts {sum(r['app_starts'] for r in rows)}, failed {sum(r['failed'] for r in rows)}")
    for title, key in (("waited (wall - CPU)", "waited"), ("CPU (worker + children)", "all_cpu"),
                       ("wall", "wall")):
        out.append(f"\n## top {top} by {title}\n| s | wall | CPU | starts | test |\n|---|---|---|---|---|")
        for r in sorted(rows, key=lambda r: -r[key])[:top]:
            out.append(f"| {r[key]:.2f} | {r['wall']:.2f} | {r['all_cpu']:.2f} | {r['app_starts']} | {r['id']} |")
    for title, group in (("kind", kind), ("file", lambda r: r["id"].split("::")[0])):
        sums: dict[str, list[float]] = defaultdict(lambda: [0, 0.0, 0.0, 0.0, 0])
        for r in rows:
            s = sums[group(r)]
            s[0] += 1
            s[1] += r["wall"]
            s[2] += r["all_cpu"]
            s[3] += r["waited"]
            s[4] += r["app_starts"]
        out.append(f"\n## by {title}\n| {title} | tests | wall | CPU | waited | starts |\n|---|---|---|---|---|---|")
        for name, (n, w, c, wt, st) in sorted(sums.items(), key=lambda kv: -kv[1][1]):
            out.append(f"| {name} | {n} | {w:.1f} | {c:.1f} | {wt:.1f} | {st} |")
    workers: dict[str, list[float]] = defaultdict(lambda: [float("inf"), 0.0, 0.0])
    for r in rows:
        w = workers[r["worker"]]
        w[0] = min(w[0], r["began"])
        w[1] = max(w[1], r["began"] + r["wall"])
        w[2] += r["wall"]
    first = min(w[0] for w in workers.values())
    out.append("\n## workers (seconds from the first test)\n| worker | first | last end | busy |\n|---|---|---|---|")
    for name, (b, e, busy) in sorted(workers.items()):
        out.append(f"| {name} | {b - first:.1f} | {e - first:.1f} | {busy:.1f} |")
    return "\n".join(out)


if __name__ == "__main__":
    print(report(Path(sys.argv[1] if len(sys.argv) > 1 else DEFAULT_DIR)))
