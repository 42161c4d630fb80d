"""``hses-tui record``, ``watch`` and ``replay --csv``: poll rounds kept in a file, printed as
they come, or exported from a recording (docs/CLI.md, "Record, watch, replay")."""

from __future__ import annotations

import argparse
import asyncio
import csv
import json
import re
import sys
import time
from typing import Any, Callable

from hses_tui.client import HSESClient, NoAnswer
from hses_tui.jsonsafe import finite
from hses_tui.record import (NotARecording, Recorder, Recording, RecordingError, RecordingWriter,
                             labels, read_values)
from hses_tui.record.session_feed import record_session
from hses_tui.session import ControllerSession
from hses_tui.record.codec import value_shown
from hses_tui.record.export import clock_text, columns_of, parse_time, write_csv

from . import watchlist
from .exits import EXIT_OK, EXIT_UNREACHABLE, EXIT_USAGE, UsageError
from .output import error

_DURATION = re.compile(r"^(\d+(?:\.\d*)?)\s*([smhd]?)$")


def parse_duration(text: str) -> float:
    """``90``, ``90s``, ``10m``, ``2h``, ``1d`` -> seconds."""
    match = _DURATION.match(str(text).strip().lower())
    if not match or float(match.group(1)) <= 0:
        raise argparse.ArgumentTypeError(f"{text!r} is not a duration (90, 90s, 10m, 2h, 1d)")
    return float(match.group(1)) * {"": 1, "s": 1, "m": 60, "h": 3600, "d": 86400}[match.group(2)]


def add_commands(command: Callable[[str, str], argparse.ArgumentParser]) -> None:
    """The three subcommands (``command(name, help)`` makes a subparser with the connection options)."""
    p = command("record", "record every poll round into FILE (gzip'd JSON lines) until ctrl-c "
                "or --duration")
    p.add_argument("file", metavar="FILE", help="the recording (strftime codes allowed: cell3-%%Y%%m%%d.hsesrec)")
    p.add_argument("--interval", metavar="S", type=float, default=argparse.SUPPRESS,
                   help="seconds between rounds (the configured interval, 0.5)")
    p.add_argument("--duration", metavar="D", type=parse_duration, help="stop after D (90s, 10m, 2h)")
    p.add_argument("--watch", metavar="ADDRESS", nargs="+", default=None,
                   help="variables to record too (B000 D010-D012 IO1001 PART_COUNT)")
    p.add_argument("--no-names", action="store_true",
                   help="do not read the controller's name files (no names, no file transfers)")
    p.add_argument("--group", default="R1", help="control group whose positions and torque are recorded (R1)")
    p.add_argument("--snapshot", metavar="S", type=float, default=10.0,
                   help="seconds between full snapshots (10); in between only changes are written")
    p.add_argument("--max-mb", metavar="MB", type=float, default=64.0,
                   help="rotate the file at this size (64): FILE.1, FILE.2, ... the oldest removed")
    p.add_argument("--keep", metavar="N", type=int, default=3, help="rotated files kept (3)")
    p = command("watch", "print watched variables every round (or on change) until ctrl-c")
    p.add_argument("addresses", nargs="+", metavar="ADDRESS|NAME",
                   help="B000 IO1001 D010 D020-D023 #20010 PART_COUNT")
    p.add_argument("--no-names", action="store_true",
                   help="do not read the controller's name files (no names, no file transfers)")
    p.add_argument("--interval", metavar="S", type=float, default=argparse.SUPPRESS,
                   help="seconds between rounds (the configured interval, 0.5)")
    p.add_argument("--changes", action="store_true", help="print a line only when a value changed")
    form = p.add_mutually_exclusive_group()
    form.add_argument("--csv", action="store_true", help="CSV with a header row")
    form.add_argument("--jsonl", action="store_true", help="one JSON object per line")
    p.add_argument("--count", metavar="N", type=int, help="stop after N lines")
    p.add_argument("--duration", metavar="D", type=parse_duration, help="stop after D (90s, 10m, 2h)")
    p = command("replay", "export a recording as CSV (--csv); hses-tui --replay FILE opens it in "
                "the monitor")
    p.add_argument("file", metavar="FILE", help="a recording (hses-tui record, --record)")
    p.add_argument("fields", nargs="*", metavar="FIELD",
                   help="columns: status job pulse cartesian torque values, or single ones "
                   "(running line D010 torque.S); default all")
    p.add_argument("--csv", action="store_true", help="write CSV to stdout")
    p.add_argument("--from", dest="t_from", metavar="T", help="from T (03:12, 03:12:05, ISO, +90s)")
    p.add_argument("--to", dest="t_to", metavar="T", help="up to T")


NO_NETWORK = {"replay"}


def check(args: Any) -> None:
    """Checks that need no network (nothing is sent when one fails)."""
    if args.command == "watch":
        watchlist.check(args.addresses)
        if args.count is not None and args.count < 1:
            raise UsageError("--count must be 1 or more")
    if args.command == "record":
        if args.watch:
            watchlist.check(args.watch)
        if args.snapshot <= 0 or args.max_mb <= 0 or args.keep < 0:
            raise UsageError("--snapshot and --max-mb must be positive, --keep 0 or more")


async def run(client: HSESClient, args: Any, settings: Any) -> int:
    if args.command == "watch":
        return await cmd_watch(client, args, settings)
    return await cmd_record(client, args, settings)


# ---------------------------------------------------------------------------------- record
async def cmd_record(client: HSESClient, args: Any, settings: Any) -> int:
    watch = await watchlist.resolve(client, args.watch or [], settings, not args.no_names,
                                    signals=False) if args.watch else watchlist.WatchList()
    targets = watch.targets
    interval = settings.interval
    if targets:
        await read_values(client, targets)  # a refused address fails now, not in the file
    path = time.strftime(args.file)
    header = {"controller": settings.name or settings.host, "host": settings.host,
              "port": settings.robot_port, "interval": interval, "group": args.group.upper(),
              "encoding": settings.encoding, "started": time.time(), "snapshot_s": args.snapshot,
              "watch": [{"address": a, **({"name": watch.names[a]} if a in watch.names else {})}
                        for a in labels(targets)]}
    try:
        writer = RecordingWriter(path, header, max_bytes=max(4096, int(args.max_mb * 1024 * 1024)),
                                 keep=args.keep)
    except RecordingError as exc:
        raise UsageError(str(exc)) from None
    recorder = Recorder(writer, snapshot_s=args.snapshot)
    # A session without an app polls (the same rounds as the monitor's --record).
    session = ControllerSession(header["controller"], client, interval=interval,
                                address=client.address)
    # The session hears the link's changes from now on; the watched values' first read (and the
    # name files) made the client ONLINE already: without this every round said OFFLINE.
    session.refresh_link()
    error(f"recording {client.address} every {interval:g} s into {path}; ctrl-c stops")
    why = "interrupted"
    stop_on = _stop_signals()
    try:
        problem = await record_session(session, recorder, targets, args.group.upper(),
                                       duration=args.duration)
        if problem:  # disk full, file gone: what was flushed stays readable
            error(problem)
            return EXIT_USAGE
        why = "stopped"
    except asyncio.CancelledError:  # SIGTERM / SIGHUP here; ctrl-c is asyncio.run's own
        if not stop_on.fired:
            raise
        return 130
    finally:
        if not writer.closed:
            try:
                recorder.close(why)
            except RecordingError as exc:
                writer.abandon()
                error(str(exc))
        error(f"{recorder.rounds} rounds ({recorder.lost} without an answer) in {path}, "
              f"{writer.bytes_written} bytes")
        stop_on.remove()
    return EXIT_UNREACHABLE if recorder.rounds and recorder.lost == recorder.rounds else EXIT_OK


class _stop_signals:
    """SIGTERM and SIGHUP cancel the recording task between two awaits (the end record is
    written), instead of interrupting a write halfway (main's handler raises wherever it is)."""

    def __init__(self) -> None:
        import signal

        self.fired = False
        self._loop = asyncio.get_running_loop()
        self._task = asyncio.current_task()
        self._installed: list[int] = []
        for name in ("SIGTERM", "SIGHUP"):
            number = getattr(signal, name, None)
            if number is None:
                continue
            try:
                self._loop.add_signal_handler(number, self._fire)
            except (NotImplementedError, RuntimeError, ValueError):
                continue
            self._installed.append(number)

    def _fire(self) -> None:
        self.fired = True
        if self._task is not None:
            self._task.cancel()

    def remove(self) -> None:
        for number in self._installed:
            self._loop.remove_signal_handler(number)


# ---------------------------------------------------------------------------------- watch
async def cmd_watch(client: HSESClient, args: Any, settings: Any) -> int:
    watch = await watchlist.resolve(client, args.addresses, settings, not args.no_names,
                                    cached_unless_named=True)
    names = watch.labels
    interval = settings.interval
    out = sys.stdout
    table = csv.writer(out, lineterminator="\n") if args.csv else None
    if table is not None:
        table.writerow(["time", *(watch.header(n) for n in names), "note"])
        out.flush()
    loop = asyncio.get_running_loop()
    start = next_due = loop.time()
    printed = gaps = 0
    last: Any = ...
    while True:
        t = time.time()
        try:
            values: dict[str, Any] | None = await watch.read(client)
            note = ""
        except NoAnswer as exc:
            values, note = None, "no answer"
            gaps += 1
            if gaps == 1:
                error(f"no answer from {client.address}: {exc}")
        if not args.changes or values != last:
            _print_round(out, table, args, t, names, values, note)
            printed += 1
            last = values
        if args.count is not None and printed >= args.count:
            break
        next_due += interval
        now = loop.time()
        if args.duration is not None and next_due - start >= args.duration:
            break
        next_due = max(next_due, now)
        await asyncio.sleep(next_due - now)
    if gaps:
        error(f"{gaps} round(s) without an answer (marked 'no answer' in the output)")
        return EXIT_UNREACHABLE
    return EXIT_OK


def _print_round(out: Any, table: Any, args: Any, t: float, names: list[str],
                 values: dict[str, Any] | None, note: str) -> None:
    when = clock_text(t)
    if table is not None:
        cells = ["" if values is None else value_shown(values[n]) for n in names]
        table.writerow([when, *cells, note])
    elif args.jsonl:
        record: dict[str, Any] = {"time": when, "t": round(t, 3)}
        if values is None:
            record["gap"] = note
        else:
            record["values"] = values
        # Strict JSON: a NaN / infinity is a flagged null, as in every --json (hses_tui/jsonsafe.py).
        out.write(json.dumps(finite(record), ensure_ascii=True, allow_nan=False) + "\n")
    elif values is None:
        out.write(f"{when}  -- {note} --\n")
    else:
        out.write(f"{when}  " + "  ".join(f"{n}={value_shown(values[n])}" for n in names) + "\n")
    out.flush()  # a line per round for a pipe, not a block every 4 KB


# ---------------------------------------------------------------------------------- replay --csv
def cmd_replay(args: Any) -> int:
    try:
        recording = Recording.open(args.file)
    except NotARecording as exc:
        raise UsageError(str(exc)) from None
    if recording.note:
        error(f"note: {args.file}: {recording.note}; exported what it holds")
    if not args.csv:
        raise UsageError("replay FILE --csv exports a recording; hses-tui --replay FILE opens it "
                         "in the monitor")
    try:
        columns = columns_of(recording, args.fields)
        start = recording.start or 0.0
        t_from = parse_time(args.t_from, start) if args.t_from else None
        t_to = parse_time(args.t_to, start) if args.t_to else None
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    count = write_csv(sys.stdout, recording, columns, t_from, t_to)
    sys.stdout.flush()
    if not count:
        error("no recorded rounds in that time range")
    return EXIT_OK


def open_replay(settings: Any, path: str) -> int:
    """``hses-tui --replay FILE``: the monitor on a recording (no controller, nothing sent)."""
    try:
        from hses_tui.tui.replay import run_replay
    except ImportError as exc:
        error(f"the terminal monitor is not available in this installation ({exc}); "
              "hses-tui replay FILE --csv exports the recording")
        return 1
    return run_replay(settings, path)


__all__ = ["NO_NETWORK", "add_commands", "check", "cmd_replay", "open_replay", "parse_duration", "run"]
