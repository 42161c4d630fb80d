"""Run every benchmark and print one table: ``python -m bench [--quick] [--json] [--only 1,4]``.

``--markdown`` prints the README's Performance table instead (bench/table.py: the goals from
bench/goals.py, the machine line with the load and the commit); ``--save FILE`` also keeps the
run's rows as JSON, which ``--show FILE [--markdown]`` prints again without running anything.
The test suite's time comes from the lead: ``--suite-seconds 173 [--suite-tests 1260]``.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import sys
import time
import traceback

if __package__ in (None, ""):  # run as a script: ``python bench/run.py``
    sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parent.parent))
    __package__ = "bench"

from .common import Row, machine  # noqa: E402
from .table import readme_table  # noqa: E402

BENCHMARKS = {
    "1": "bench.b1_roundtrip",
    "2": "bench.b2_snapshot",
    "3": "bench.b3_bulk",
    "4": "bench.b4_files",
    "5": "bench.b5_app",
    "6": "bench.b6_scale",
    "7": "bench.b7_startup",
    "9": "bench.b9_record",
    "8": "bench.b8_exporter",
    "10": "bench.b10_late_defence",
    "11": "bench.b11_fleet",
    "12": "bench.b12_poll_thread",
}


def _fmt(value: float | None) -> str:
    if value is None:
        return "-"
    if abs(value) >= 100:
        return f"{value:,.0f}"
    if abs(value) >= 10:
        return f"{value:.1f}"
    return f"{value:.2f}"


def table(rows: list[Row]) -> str:
    """A Markdown table (readable in a terminal and pasteable into RESULTS.md / README)."""
    head = ["benchmark", "case", "ours", "unit", "baseline", "ratio", "goal", "met"]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    for r in rows:
        ratio = "-" if r.ratio is None else f"{r.ratio:.2f}x"
        met = "" if r.met is None else ("yes" if r.met else "NO")
        base = "-" if r.baseline is None else f"{_fmt(r.baseline)} ({r.baseline_label})"
        lines.append(f"| {r.bench} | {r.case} | {_fmt(r.value)} | {r.unit} | {base} | {ratio} | {r.goal} | {met} |")
    return "\n".join(lines)


def details(rows: list[Row]) -> str:
    """The extra figures of each row (simulator CPU, request counts, ...), one line per row."""
    lines = []
    for r in rows:
        if r.extra:
            parts = ", ".join(f"{k}={_fmt(v) if isinstance(v, float) else v}" for k, v in r.extra.items())
            lines.append(f"- {r.bench} / {r.case}: {parts}")
    return "\n".join(lines)


def rows_from_json(path: str) -> tuple[dict, list[Row], dict]:
    with open(path) as f:
        report = json.load(f)
    rows = []
    for r in report["rows"]:
        r = dict(r)
        r.pop("ratio", None)
        rows.append(Row(**r))
    return report["machine"], rows, report.get("failures", {})


def run(selected: list[str], quick: bool, smoke: bool = False) -> tuple[list[Row], dict[str, str]]:
    rows: list[Row] = []
    failures: dict[str, str] = {}
    for key in selected:
        module = importlib.import_module(BENCHMARKS[key])
        t0 = time.perf_counter()
        print(f"running {module.NAME} ...", file=sys.stderr, flush=True)
        try:
            rows.extend(module.run(quick=quick, smoke=smoke))
        except Exception as exc:  # one broken benchmark must not hide the others' figures
            failures[module.NAME] = f"{type(exc).__name__}: {exc}"
            traceback.print_exc()
        print(f"  {time.perf_counter() - t0:.1f} s", file=sys.stderr, flush=True)
    return rows, failures


def _header(info: dict, quick: bool, smoke: bool) -> str:
    run = "".join([f", commit {info['commit']}" if "commit" in info else "",
                   f", load average {info['load_avg'][0]:.2f} at the start" if "load_avg" in info else ""])
    return (f"Machine: {info['nproc']} CPUs, {info['cpu_model']}, Python {info['python']}, "
            f"Textual {info['textual']}, {info['platform']}; {info['date_utc']}{run}"
            f"{' (smoke mode)' if smoke else ' (quick mode)' if quick else ''}\n")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench", description=__doc__)
    parser.add_argument("--quick", action="store_true", help="a few seconds per benchmark")
    parser.add_argument("--smoke", action="store_true",
                        help="the least that exercises each benchmark (for tests; figures mean nothing)")
    parser.add_argument("--json", action="store_true", help="machine-readable output on stdout")
    parser.add_argument("--only", default="", help="comma-separated benchmark numbers, e.g. 1,4")
    parser.add_argument("--show", metavar="JSON", help="print the table of an earlier --json run; run nothing")
    parser.add_argument("--markdown", action="store_true",
                        help="print the README's Performance table (machine line, goals, met)")
    parser.add_argument("--save", metavar="JSON", help="also write the run's rows to this file (as --json)")
    parser.add_argument("--suite-seconds", type=float, metavar="S",
                        help="the README's test command's wall time on this machine (the lead measures it)")
    parser.add_argument("--suite-tests", type=int, metavar="N", help="how many tests that run had")
    args = parser.parse_args(argv)
    if args.show:
        info, rows, failures = rows_from_json(args.show)
        if args.markdown:
            print(readme_table(rows, info, args.suite_seconds, args.suite_tests))
        else:
            print(_header(info, False, False))
            print(table(rows) + "\n\n" + details(rows))
        return 1 if failures else 0
    selected = [k.strip() for k in args.only.split(",") if k.strip()] or list(BENCHMARKS)
    unknown = [k for k in selected if k not in BENCHMARKS]
    if unknown:
        parser.error(f"unknown benchmark(s) {', '.join(unknown)}; choose from {', '.join(BENCHMARKS)}")
    info = machine()
    rows, failures = run(selected, args.quick, args.smoke)
    info["finished_utc"] = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    info["load_avg_end"] = list(os.getloadavg())
    report = {"machine": info, "quick": args.quick, "smoke": args.smoke, "rows": [r.as_dict() for r in rows],
              "failures": failures}
    if args.save:
        with open(args.save, "w") as f:
            json.dump(report, f, indent=2)
            f.write("\n")
    if args.json:
        json.dump(report, sys.stdout, indent=2)
        print()
    elif args.markdown:
        print(readme_table(rows, info, args.suite_seconds, args.suite_tests))
        for name, problem in failures.items():
            print(f"\nFAILED {name}: {problem}")
    else:
        print(_header(info, args.quick, args.smoke))
        print(table(rows) + "\n\n" + details(rows))
        for name, problem in failures.items():
            print(f"\nFAILED {name}: {problem}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
