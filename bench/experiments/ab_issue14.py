"""Issue 14's before/after for every goal in one command: an old tree and this one taking turns,
beside yrcom 0.3.1 and the plain loops.

    git worktree add /tmp/hses-before 8a0bc7d      # before any of issue 14's work (read-only)
    python -m bench.experiments.ab_issue14 /tmp/hses-before [--rounds N] [--markdown] [--json]

Each measurement is a fresh process (bench/experiments/ab_worker.py, or the CLI itself) whose
``hses_tui`` is the old tree's or this tree's (PYTHONPATH), against benchmark simulators in
their own process (bench.simproc, this tree's: the same for every contender). Every round runs
every contender once per goal, the contenders' order turning each round; figures are medians
with their min-max. The goals (bench/goals.py):

- client CPU per request (read_status) and per dashboard snapshot (six reads, burst), full speed:
  the blocking driver (the CLI's, scripts', the poll thread's), the asyncio client (the app's) as
  a reference row, yrcom, the blocking socket loop (the floor) and bench 1's bare asyncio loop
  (the asyncio row's floor);
- plural decode (one answer of 100 B / 100 D values, pure CPU) and the whole plural read;
- file transfers at 0 ms service (1 MiB and 200 job files, down and up, both drivers) and at
  15 ms service in a short form (16 KiB and 10 job files), wall time, beside yrcom and the
  lock-step loop; every byte compared;
- ``hses-tui status --json`` end to end (wall and CPU, compiled bytecode as an install has),
  beside the one-shot yrcom script and ``python -c pass``; with valgrind present, the
  instructions executed (callgrind, once per contender: the load does not move them).

A contender the old tree lacks (8a0bc7d has no blocking driver) shows "-". Run time on the
2-core VM: a round 35-60 s, callgrind 40-60 s; the default 5 rounds about 3.5-6 minutes (measured
loaded, bench/RESULTS.md). ``--show FILE`` prints the tables of a run kept with ``--save FILE``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench import goals
from bench.common import ROOT, SimProcess, machine

WORKER = Path(__file__).with_name("ab_worker.py")
CASES = ("down_big", "down_small", "up_big", "up_small")
# Work per measurement (sized so the default rounds fit in 10 minutes on this 2-core VM).
COUNTS = {"request": 3000, "snapshot": 500, "plural": 1000, "decode": 2000}
SHORT = {"big": "BIG16.BIN", "big_size": 16 * 1024, "small": 10}  # the 15 ms form
REPEATS = 3  # transfers at 0 ms: each case 3 times per process (0.02-0.2 s each), the median


class Trees:
    def __init__(self, old: Path) -> None:
        self.path = {"before": old.resolve(), "after": ROOT}

    def has_blocking(self, tree: str) -> bool:
        return (self.path[tree] / "hses_tui" / "client" / "blocking.py").exists()


def worker(tree: Path, job: dict) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree))
    done = subprocess.run([sys.executable, str(WORKER), json.dumps(job)], cwd=tree, env=env,
                          capture_output=True, text=True, timeout=600)
    if done.returncode != 0:
        raise RuntimeError(f"{job['kind']} {job['driver']} in {tree}: {done.stderr[-1500:]}")
    out = json.loads(done.stdout.strip().splitlines()[-1])
    if Path(out.pop("tree")) != tree:  # the tree's hses_tui was measured, not another's
        raise RuntimeError(f"{job['kind']} {job['driver']}: measured {out} instead of {tree}")
    return out


def contenders(kind: str, trees: Trees) -> list[tuple[str, str]]:
    """(tree or 'peer'/'floor', driver) for one goal; the old tree's missing driver left out."""
    ours = [("before", "asyncio"), ("after", "blocking"), ("after", "asyncio")]
    if trees.has_blocking("before"):
        ours.insert(1, ("before", "blocking"))
    if kind == "decode":
        return [("before", "codec"), ("after", "codec"), ("peer", "yrcom")]
    if kind == "plural":
        return ours + [("peer", "yrcom")]
    floors = [("floor", "loop"), ("floor", "asyncio-loop")] if kind == "request" else [("floor", "loop")]
    return ours + [("peer", "yrcom")] + floors


def turn(items: list, round_: int) -> list:
    shift = round_ % len(items)
    return items[shift:] + items[:shift]


class Samples(dict):
    def add(self, key: tuple, value: float) -> None:
        self.setdefault(key, []).append(value)


# -- status --json end to end --------------------------------------------------------------------
def startup_argv(who: str, trees: Trees, robot: int, files: int) -> tuple[list[str], Path]:
    if who == "yrcom":
        script = ("import json, yrcom\n"
                  f"c = yrcom.HsesClient('127.0.0.1', port={robot}, timeout=0.5)\nc.open()\n"
                  "print(json.dumps(c.read_status(), indent=2))\nc.close()\n")
        return [sys.executable, "-c", script], ROOT
    if who == "pass":
        return [sys.executable, "-c", "pass"], ROOT
    return ([sys.executable, "-m", "hses_tui", "status", "--json", "--host", "127.0.0.1", "--port",
             str(robot), "--file-port", str(files)], trees.path[who])


def startup_env(tree: Path, cache: str, config_home: str) -> dict:
    env = {k: v for k, v in os.environ.items() if not k.startswith("HSES_TUI_")}
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env.update(PYTHONPATH=str(tree), PYTHONPYCACHEPREFIX=cache,  # compiled, as an install is
               XDG_CONFIG_HOME=config_home)  # no config file: both trees read none
    return env


def startup_once(argv: list[str], cwd: Path, env: dict) -> tuple[float, float]:
    """Wall and CPU (user + system) seconds of one run to its end."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(argv, cwd=cwd, env=env, capture_output=True, timeout=60)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0 or (argv[-1] != "pass" and not done.stdout.strip()):
        raise RuntimeError(f"{argv[:4]}: exit {done.returncode}: {done.stderr.decode(errors='replace')[-800:]}")
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def instructions(argv: list[str], cwd: Path, env: dict, scratch: str) -> float | None:
    """Instructions executed (millions), callgrind; None without valgrind."""
    valgrind = shutil.which("valgrind")
    if valgrind is None:
        return None
    out = os.path.join(scratch, "callgrind.out")
    done = subprocess.run([valgrind, "--tool=callgrind", f"--callgrind-out-file={out}", *argv], cwd=cwd,
                          env=env, capture_output=True, text=True, timeout=600)
    for line in done.stderr.splitlines():
        if "Collected :" in line and done.returncode == 0:
            return int(line.rsplit(":", 1)[1]) / 1e6
    raise RuntimeError(f"callgrind {argv[:4]}: exit {done.returncode}: {done.stderr[-800:]}")


# -- the run ---------------------------------------------------------------------------------------
def measure(trees: Trees, rounds: int, callgrind: bool, log) -> tuple[Samples, dict]:
    samples = Samples()
    once: dict[str, float | None] = {}
    from bench.b4_files import LockStep
    from bench.simproc import BIG_FILE, SMALL_JOBS, big_file, small_job

    with tempfile.TemporaryDirectory(prefix="ab14-") as scratch, \
            SimProcess(config={"motion": False}, files=True, max_seconds=3600) as sim, \
            SimProcess(config={"motion": False}, faults={"service_ms": 15.0}, files=True,
                       max_seconds=3600) as paced:
        data = Path(scratch, "data")
        data.mkdir()
        (data / BIG_FILE).write_bytes(big_file())
        (data / SHORT["big"]).write_bytes(big_file(SHORT["big_size"]))
        for n in range(SMALL_JOBS):
            (data / f"J{n:04d}.JBI").write_bytes(small_job(n))
        robot, files = sim.addresses[0]
        robot15, files15 = paced.addresses[0]
        seeder = LockStep(files15)  # the short form's big file, on the paced simulator
        seeder.upload(SHORT["big"], (data / SHORT["big"]).read_bytes())
        seeder.close()
        cache, config_home = Path(scratch, "pyc"), Path(scratch, "config")
        config_home.mkdir()
        who_starts = ["before", "after", "yrcom", "pass"]
        envs = {who: startup_env(trees.path.get(who, ROOT), str(cache), str(config_home))
                for who in who_starts}
        for who in who_starts:  # fill the bytecode cache once, as an install does
            startup_once(*startup_argv(who, trees, robot, files), envs[who])

        def job(kind: str, driver: str, tag: str, **more) -> dict:
            base = {"kind": kind, "driver": driver, "robot": robot, "files": files, "root": str(ROOT),
                    "n": COUNTS.get(kind, 0), "data": str(data), "tag": tag}
            return {**base, **more}

        for r in range(rounds):
            log(f"round {r + 1}/{rounds}")
            for kind in ("request", "snapshot", "plural", "decode"):
                for tree, driver in turn(contenders(kind, trees), r):
                    path = trees.path.get(tree, ROOT)
                    out = worker(path, job(kind, "blocking" if driver == "codec" else driver, "X"))
                    for field, value in out.items():
                        samples.add((kind, tree, driver, field), value)
            forms = (("0ms", (robot, files, BIG_FILE, SMALL_JOBS, REPEATS)),
                     ("15ms", (robot15, files15, SHORT["big"], SHORT["small"], 1)))  # 15 ms: steady
            for form, (rp, fp, big, small, repeats) in forms:
                for tree, driver in turn(contenders("files", trees), r):
                    scratch_up = Path(scratch, f"up-{tree}-{driver}")
                    scratch_up.mkdir(exist_ok=True)
                    tag = {"before": "B", "after": "A", "peer": "Y", "floor": "L"}[tree] + driver[0].upper()
                    out = worker(trees.path.get(tree, ROOT),
                                 job("files", driver, tag, robot=rp, files=fp, big=big, small=small,
                                     scratch=str(scratch_up), timeout=2.0, repeats=repeats))
                    for field, value in out.items():
                        samples.add((f"files {form}", tree, driver, field), value)
            for who in turn(who_starts, r):
                wall, spent = startup_once(*startup_argv(who, trees, robot, files), envs[who])
                samples.add(("startup", who, "", "wall_s"), wall)
                samples.add(("startup", who, "", "cpu_s"), spent)
        if callgrind:
            log("instructions (callgrind)")
            for who in who_starts:
                once[who] = instructions(*startup_argv(who, trees, robot, files), envs[who], scratch)
    return samples, once


# -- the tables ------------------------------------------------------------------------------------
class Figures:
    """Medians and 'median (min-max)' cells of the samples, by (goal, tree, driver, field)."""

    def __init__(self, samples: Samples, scale: float = 1.0) -> None:
        self.samples, self.scale = samples, scale

    def med(self, *key: str) -> float | None:
        values = self.samples.get(key)
        return statistics.median(values) if values else None

    def cell(self, *key: str) -> str:
        values = self.samples.get(key)
        if not values:
            return "-"
        k = self.scale
        return f"{statistics.median(values) * k:.3g} ({min(values) * k:.3g}-{max(values) * k:.3g})"


def _ratio(a: float | None, b: float | None) -> str:
    return "-" if not a or not b else f"{a / b:.2f}x"


def _met(value: bool | None) -> str:
    return "-" if value is None else "yes" if value else "NO"


def cpu_table(samples: Samples) -> list[str]:
    f = Figures(samples)
    lines = ["| goal (client CPU, µs) | driver | before | after | yrcom 0.3.1 | floor (the driver's loop) | "
             "after / yrcom | before / yrcom | goal | met |", "|---|---|---|---|---|---|---|---|---|---|"]
    spec = [("per request (read_status), full speed", "request", "us", goals.REQUEST_CPU),
            ("per dashboard snapshot (6 reads, burst)", "snapshot", "us", goals.SNAPSHOT_CPU),
            ("plural read B000-B099, whole request", "plural", "B_us", goals.PLURAL),
            ("plural read D000-D099, whole request", "plural", "D_us", goals.PLURAL),
            ("plural decode, 100 B values (no socket)", "decode", "B_us", goals.PLURAL),
            ("plural decode, 100 D values (no socket)", "decode", "D_us", goals.PLURAL)]
    for title, kind, field, goal in spec:
        peer = f.med(kind, "peer", "yrcom", field)
        for driver in ("codec",) if kind == "decode" else ("blocking", "asyncio"):
            after, before = f.med(kind, "after", driver, field), f.med(kind, "before", driver, field)
            judged = driver != "asyncio"  # the asyncio client (the app's) is a reference row
            met = goal.met(after / peer) if judged and after and peer else None
            lines.append(
                f"| {title} | {driver}{'' if judged else ' (reference)'} | {f.cell(kind, 'before', driver, field)} | "
                f"{f.cell(kind, 'after', driver, field)} | {f.cell(kind, 'peer', 'yrcom', field)} | "
                f"{f.cell(kind, 'floor', 'loop' if judged else 'asyncio-loop', field)} | "
                f"{_ratio(after, peer)} | {_ratio(before, peer)} | "
                f"{goal.text if judged else '-'} | {_met(met)} |")
    return lines


def transfer_table(samples: Samples) -> list[str]:
    f = Figures(samples, 1e3)
    sizes = {"0ms": ("1 MiB", "200 job files", ""), "15ms": ("16 KiB", "10 job files", ", 15 ms service")}
    lines = ["| transfer (wall ms) | driver | before | after | yrcom 0.3.1 | lock-step loop | "
             "after speed / yrcom | before speed / yrcom | after speed / loop | after CPU / yrcom's | goal | met |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for form, (big, small, served) in sizes.items():
        kind = f"files {form}"
        for case in CASES:
            field, cpu = f"{case}_s", f"{case}_cpu_s"
            what = big if case.endswith("big") else small
            title = f"{'download' if case.startswith('down') else 'upload'} {what}{served}"
            peer, loop = f.med(kind, "peer", "yrcom", field), f.med(kind, "floor", "loop", field)
            for driver in ("blocking", "asyncio"):
                after, before = f.med(kind, "after", driver, field), f.med(kind, "before", driver, field)
                judged = driver == "blocking"  # the CLI's; the asyncio client is the app's
                met = goals.transfer_met(peer / after, loop / after) if judged and after else None
                lines.append(
                    f"| {title} | {driver}{'' if judged else ' (reference)'} | "
                    f"{f.cell(kind, 'before', driver, field)} | {f.cell(kind, 'after', driver, field)} | "
                    f"{f.cell(kind, 'peer', 'yrcom', field)} | {f.cell(kind, 'floor', 'loop', field)} | "
                    f"{_ratio(peer, after)} | {_ratio(peer, before)} | {_ratio(loop, after)} | "
                    f"{_ratio(f.med(kind, 'after', driver, cpu), f.med(kind, 'peer', 'yrcom', cpu))} | "
                    f"{goals.TRANSFER_TEXT if judged else '-'} | {_met(met)} |")
    return lines


def startup_table(samples: Samples, once: dict) -> list[str]:
    f = Figures(samples, 1e3)
    lines = ["| `status --json`, end to end | wall (ms) | CPU, user + sys (ms) | instructions (M, callgrind) |",
             "|---|---|---|---|"]
    names = {"pass": "`python -c pass`", "before": "`hses-tui status --json`, before",
             "after": "`hses-tui status --json`, after", "yrcom": "the one-shot yrcom 0.3.1 script"}
    for who, name in names.items():
        count = once.get(who)
        lines.append(f"| {name} | {f.cell('startup', who, '', 'wall_s')} | {f.cell('startup', who, '', 'cpu_s')} | "
                     f"{'-' if count is None else f'{count:.1f}'} |")

    def versus(get) -> str:
        return f"{_ratio(get('after'), get('yrcom'))} (before {_ratio(get('before'), get('yrcom'))})"
    wall, spent = (versus(lambda who, k=k: f.med("startup", who, "", k)) for k in ("wall_s", "cpu_s"))
    lines.append(f"| after / yrcom | {wall} | {spent} | {versus(once.get) if once.get('after') else '-'} |")
    ours, peer = f.med("startup", "after", "", "wall_s"), f.med("startup", "yrcom", "", "wall_s")
    verdict = f"\nGoal {goals.STARTUP.text}, wall: {_met(goals.STARTUP.met(ours / peer) if ours and peer else None)}"
    if once.get("after") and once.get("yrcom"):
        verdict += ("; in instructions, which the load does not move: "
                    f"{_met(goals.STARTUP.met(once['after'] / once['yrcom']))}")
    return lines + [verdict + "."]


TRANSFER_NOTE = (f"Transfers: wall time, each case the median of {REPEATS} in its process (the 15 ms form: "
                 "1); a speed ratio >= 1 is as fast or faster. On a loaded machine a client that spends "
                 "more CPU per block also waits longer for a core: the CPU column shows how much of a gap "
                 "that can be.")


def markdown(samples: Samples, once: dict, header: str) -> str:
    return "\n".join([header, "", *cpu_table(samples), "", *transfer_table(samples), "", TRANSFER_NOTE, "",
                      *startup_table(samples, once)])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.experiments.ab_issue14", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("old", type=Path, nargs="?", help="a checkout of the commit before the work (8a0bc7d)")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--markdown", action="store_true", help="the tables for bench/RESULTS.md")
    parser.add_argument("--json", action="store_true", help="every sample, machine-readable, on stdout")
    parser.add_argument("--save", metavar="JSON", help="also keep every sample in this file")
    parser.add_argument("--show", metavar="JSON", help="print the tables of a saved run; run nothing")
    parser.add_argument("--no-callgrind", action="store_true", help="skip the instruction counts")
    args = parser.parse_args(argv)
    if args.show:
        with open(args.show) as f:
            report = json.load(f)
        samples = Samples({tuple(k.split(" | ")): v for k, v in report["samples"].items()})
        print(markdown(samples, report["instructions_m"], report["header"]))
        return 0
    if args.old is None or not (args.old / "hses_tui" / "__init__.py").exists():
        parser.error(f"{args.old} is not a checkout of hses-tui (git worktree add /tmp/hses-before 8a0bc7d)")
    try:
        import yrcom  # noqa: F401
    except ImportError:
        parser.error("yrcom is not installed: pip install -e '.[bench]'")
    trees = Trees(args.old)
    info = machine()
    started = time.monotonic()
    samples, once = measure(trees, args.rounds, not args.no_callgrind,
                            lambda text: print(text, file=sys.stderr, flush=True))
    took = time.monotonic() - started
    old_commit = subprocess.run(["git", "-C", str(args.old), "rev-parse", "--short", "HEAD"],
                                capture_output=True, text=True).stdout.strip() or str(args.old)
    header = (f"`python -m bench.experiments.ab_issue14 {args.old} --rounds {args.rounds}`: before {old_commit}, "
              f"after {info['commit']}; {info['nproc']} CPUs, {info['cpu_model']}, Python {info['python']}; "
              f"{info['date_utc']}, {took / 60:.1f} min; load average {info['load_avg'][0]:.2f} at the start, "
              f"{os.getloadavg()[0]:.2f} at the end. Medians of {args.rounds} rounds (min-max), each "
              "measurement a fresh process, the contenders in turns; \"-\": the tree has no such driver.")
    report = {"header": header, "machine": info, "seconds": took, "instructions_m": once,
              "samples": {" | ".join(k): v for k, v in samples.items()}}
    if args.save:
        with open(args.save, "w") as f:
            json.dump(report, f, indent=2)
    if args.json:
        json.dump(report, sys.stdout, indent=2)
        print()
    elif args.markdown:
        print(markdown(samples, once, header))
    else:
        print(header)
        for key in sorted(samples, key=lambda k: tuple(map(str, k))):
            values = samples[key]
            print(f"{' '.join(k for k in key if k):44s} {statistics.median(values):10.4g}  "
                  f"({min(values):.4g}-{max(values):.4g})")
        for who, count in once.items():
            print(f"{'startup ' + who + ' instructions (M)':44s} {'-' if count is None else f'{count:10.1f}'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
