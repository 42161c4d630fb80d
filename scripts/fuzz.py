#!/usr/bin/env python3
"""Fuzz the codec and the simulator's request handlers (issue 5, full form).

    .venv/bin/python scripts/fuzz.py                  # 1 000 000 inputs per target, 2 processes
    .venv/bin/python scripts/fuzz.py --count 50000    # shorter
    .venv/bin/python scripts/fuzz.py --atheris 1000000  # also coverage-guided (if atheris installed)

Prints a table; exits 1 when any input raised an untyped exception, hung, or got an answer no
controller would send. The CI form is tests/test_fuzz_*.py.
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from reliability.fuzzing import Report, fuzz_parallel, seed_requests  # noqa: E402


def run_atheris(runs: int) -> Report:
    report = Report("sim + codec (atheris, coverage-guided)")
    try:
        import atheris  # noqa: F401
    except ImportError:
        report.examples.append("atheris is not installed (pip install atheris into .venv)")
        return report
    with tempfile.TemporaryDirectory() as work:
        corpus = Path(work) / "corpus"
        corpus.mkdir()
        for i, datagram in enumerate(seed_requests()):
            (corpus / f"seed{i:03d}").write_bytes(datagram)
        started = time.monotonic()
        proc = subprocess.run([sys.executable, "-m", "reliability.atheris_target", f"-runs={runs}",
                               "-max_len=600", "-timeout=2", "-rss_limit_mb=1024", str(corpus)],
                              cwd=work, env=dict(os.environ, PYTHONPATH=str(REPO)), capture_output=True,
                              text=True, timeout=3600)
        report.seconds = time.monotonic() - started
        tail = proc.stderr.strip().splitlines()
        done = [line for line in tail if line.startswith("Done ")]
        report.inputs = int(done[-1].split()[1]) if done else 0
        if proc.returncode != 0:
            report.failures = 1
            report.examples.extend(tail[-15:])
        crashes = list(Path(work).glob("crash-*")) + list(Path(work).glob("timeout-*"))
        for c in crashes:
            report.examples.append(f"{c.name}: {c.read_bytes().hex()}")
        report.hangs = len(list(Path(work).glob("timeout-*")))
    return report


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--count", type=int, default=1_000_000, help="inputs per target (default 1 000 000)")
    parser.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--atheris", type=int, default=0, metavar="RUNS",
                        help="also run atheris for RUNS inputs (coverage-guided)")
    parser.add_argument("--markdown", action="store_true", help="print the table in Markdown")
    args = parser.parse_args(argv)

    reports = []
    for target, label in (("codec", "codec: decode_answer/request, every read's decoder, file list"),
                          ("sim", "simulator: handle_robot / handle_file")):
        r = fuzz_parallel(target, args.count, args.workers, args.seed)
        r.target = label
        reports.append(r)
        print(f"{label}: {r.inputs} inputs in {r.seconds:.1f} s", file=sys.stderr, flush=True)
    if args.atheris:
        reports.append(run_atheris(args.atheris))

    print(f"# fuzz run {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {platform.node()}, "
          f"{os.cpu_count()} cores, Python {platform.python_version()}, seed {args.seed}")
    head = ("target", "inputs", "typed errors", "answers checked", "failures", "hangs", "seconds")
    rows = [(r.target, str(r.inputs), str(r.typed_errors), str(r.answers), str(r.failures), str(r.hangs),
             f"{r.seconds:.1f}") for r in reports]
    if args.markdown:
        print("| " + " | ".join(head) + " |")
        print("|" + "---|" * len(head))
        for row in rows:
            print("| " + " | ".join(row) + " |")
    else:
        widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(head)]
        print("  ".join(h.ljust(w) for h, w in zip(head, widths)))
        for row in rows:
            print("  ".join(c.ljust(w) for c, w in zip(row, widths)))
    bad = False
    for r in reports:
        for example in r.examples:
            print(f"  {r.target}: {example[:500]}")
        bad = bad or r.failures > 0 or r.hangs > 0
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
