#!/usr/bin/env python3
"""Soak run (issue 5): the app at 10 Hz against a simulator with 10 % loss and periodic restarts.

    .venv/bin/python scripts/soak.py                    # one hour (the issue's bench run)
    .venv/bin/python scripts/soak.py --duration 600     # ten minutes
    .venv/bin/python scripts/soak.py --duration 600 --markdown > soak.md

Prints samples (memory, queues, ids, sessions, tasks) and a verdict: memory flat, no growing
queue, no stuck transfer, counters add up. Exit status 1 on a problem. 127.0.0.1 only.
"""

from __future__ import annotations

import argparse
import asyncio
import os
import platform
import sys
import tempfile
import time
from dataclasses import astuple, fields
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from reliability.soak import Sample, soak  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=3600.0, help="seconds (default 3600)")
    parser.add_argument("--loss", type=float, default=0.10, help="datagram loss (default 0.10)")
    parser.add_argument("--restart-every", type=float, default=120.0, help="seconds between restarts")
    parser.add_argument("--sample-every", type=float, default=15.0, help="seconds between samples")
    parser.add_argument("--download-every", type=float, default=45.0, help="seconds between downloads")
    parser.add_argument("--markdown", action="store_true")
    args = parser.parse_args(argv)
    os.environ.setdefault("TEXTUAL_ANIMATIONS", "none")

    def progress(s: Sample) -> None:
        print(f"  t={s.t:7.1f}s rss={s.rss_mb:6.1f}MB objects={s.objects} queue={s.message_queue} "
              f"ids in flight/quarantined/recent={s.in_flight}/{s.quarantined}/{s.recent} "
              f"sim sessions={s.sim_sessions} tasks={s.tasks} workers={s.workers} rounds={s.rounds} {s.link}",
              file=sys.stderr, flush=True)

    with tempfile.TemporaryDirectory(prefix="hses-soak-") as tmp:
        result = asyncio.run(soak(args.duration, Path(tmp), args.loss, args.restart_every,
                                  sample_every=args.sample_every, download_every=args.download_every,
                                  progress=progress))
    head = [f.name for f in fields(Sample)]
    print(f"# soak {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {platform.node()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}: {result.seconds:.0f} s at 10 Hz, loss {args.loss:.0%}, "
          f"restart every {args.restart_every:g} s ({result.restarts} restarts), {result.downloads} downloads")
    rows = result.samples
    step = max(1, len(rows) // 20)
    shown = rows[::step] + ([rows[-1]] if rows and rows[-1] is not rows[::step][-1] else [])
    if args.markdown:
        print("| " + " | ".join(head) + " |")
        print("|" + "---|" * len(head))
        for s in shown:
            print("| " + " | ".join(f"{v:.1f}" if isinstance(v, float) else str(v) for v in astuple(s)) + " |")
    else:
        print("  ".join(head))
        for s in shown:
            print("  ".join(f"{v:.1f}" if isinstance(v, float) else str(v) for v in astuple(s)))
    print()
    rss = result.growth("rss_mb")
    objects = result.growth("objects")
    print(f"memory: RSS growth {rss:+.1f} MB (median of the last quarter minus the second quarter); "
          f"Python objects {objects:+.0f}")
    queue_max = max((s.message_queue for s in rows), default=0)
    print(f"queues: app message queue max {queue_max}; ids in flight max {max((s.in_flight for s in rows), default=0)}; "
          f"quarantined max {max((s.quarantined for s in rows), default=0)} (of 255); "
          f"simulator file sessions max {max((s.sim_sessions for s in rows), default=0)}; "
          f"asyncio tasks {rows[0].tasks if rows else 0}->{rows[-1].tasks if rows else 0}")
    print(f"transfers: {result.downloads} downloads, {result.downloads_ok} complete, {result.downloads_failed} failed "
          f"cleanly, {result.stuck} stuck")
    for key, value in result.counters.items():
        print(f"  {key}: {value}")
    problems = list(result.problems)
    if rss == rss and rss > 20:
        problems.append(f"RSS grew {rss:.1f} MB")
    if result.stuck:
        problems.append(f"{result.stuck} stuck transfer(s)")
    if queue_max > 50:
        problems.append(f"app message queue reached {queue_max}")
    print("verdict: " + ("PASS" if not problems else "FAIL: " + "; ".join(problems)))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
