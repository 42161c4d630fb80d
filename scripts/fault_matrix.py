#!/usr/bin/env python3
"""The fault matrix of issue 5, by one command: a table of fault, what was done, result.

    .venv/bin/python scripts/fault_matrix.py              # full run (a few minutes)
    .venv/bin/python scripts/fault_matrix.py --quick      # the CI-sized workload
    .venv/bin/python scripts/fault_matrix.py --only network,local --markdown

Everything runs on 127.0.0.1 against the simulator, through the real client and the real app
(Textual pilot; the SIGHUP row starts the real app in a subprocess under a pty). Exit status 1
when a row FAILs (LIMIT rows are protocol limits, documented in docs/RELIABILITY.md).
"""

from __future__ import annotations

import argparse
import asyncio
import os
import platform
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from reliability.common import Scale, format_table, markdown_table, verdict_word  # noqa: E402
from reliability.matrix import GROUPS, run_matrix  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="CI-sized workload")
    parser.add_argument("--only", default=",".join(GROUPS), help=f"groups to run ({','.join(GROUPS)})")
    parser.add_argument("--no-app-timing", action="store_true",
                        help="skip the app's OFFLINE/STALE/recovery timing for each network fault")
    parser.add_argument("--markdown", action="store_true", help="print the table in Markdown")
    args = parser.parse_args(argv)
    groups = tuple(g.strip() for g in args.only.split(",") if g.strip())
    unknown = [g for g in groups if g not in GROUPS]
    if unknown:
        parser.error(f"unknown group(s) {', '.join(unknown)}; choose from {', '.join(GROUPS)}")
    scale = Scale.quick() if args.quick else Scale.full()
    started = time.monotonic()

    def progress(row) -> None:
        print(f"  {verdict_word(row):5} {row.fault}", file=sys.stderr, flush=True)

    rows = asyncio.run(run_matrix(scale, groups, app_timing=not args.no_app_timing, progress=progress))
    print(f"# fault matrix {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {platform.node()}, "
          f"{os.cpu_count()} cores, Python {platform.python_version()}, "
          f"{'quick' if args.quick else 'full'} ({scale.reads} reads + {scale.writes} writes per network row), "
          f"{time.monotonic() - started:.0f} s")
    print(markdown_table(rows) if args.markdown else format_table(rows))
    return 1 if any(r.ok is False for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
