"""``hses-tui``: open the monitor, run the simulator, or script a controller from the shell.

Exit status: 0 success, 1 the controller refused (its reason in words), 2 usage error (including
"not permitted" and invalid values: nothing was sent), 3 timeout or unreachable (a write or
control command says "outcome unknown"). Never a traceback for an expected error.

Start-up cost matters for scripts: textual is imported only when the app opens, rich only when a
human-readable table or progress bar is printed (docs/CLI.md).
"""

from __future__ import annotations

import argparse
import asyncio
import hashlib
import json
import os
import sys
import time
from dataclasses import fields, is_dataclass
from enum import Enum
from pathlib import Path
from typing import Any, Callable, Sequence

from hses_tui import protocol as P
from hses_tui.client import (HSESClient, LocalFileError, NotPermitted, OutcomeUnknown,
                             TransferError, Unreachable)
from hses_tui.config import ConfigError, Settings, describe, load_settings

__all__ = ["main", "build_parser", "EXIT_OK", "EXIT_REFUSED", "EXIT_USAGE", "EXIT_UNREACHABLE"]

EXIT_OK, EXIT_REFUSED, EXIT_USAGE, EXIT_UNREACHABLE = 0, 1, 2, 3
EXIT_INTERNAL = 70  # EX_SOFTWARE: a bug, not the operator's or the controller's doing
PROG = "hses-tui"


class UsageError(Exception):
    """A command-line mistake found after parsing (exit 2)."""


# ============================================================================ parser

def _connection_options(parser: argparse.ArgumentParser, default: Any) -> None:
    """Options accepted before and after the subcommand (``default`` SUPPRESS on subparsers so a
    missing option there does not hide one given before the subcommand)."""
    d = {"default": default}
    group = parser.add_argument_group("controller")
    group.add_argument("--host", metavar="H", help="controller address (name or IP)", **d)
    group.add_argument("--port", metavar="P", type=int, help="robot-control port (10040)", **d)
    group.add_argument("--file-port", metavar="F", type=int, help="file-control port (10041)", **d)
    group.add_argument("--profile", metavar="NAME", help="a [controllers.NAME] entry of the config file", **d)
    group.add_argument("--config", metavar="FILE", help="config file (default: platform config folder)", **d)
    group.add_argument("--timeout", metavar="S", type=float, help="seconds per request (0.5)", **d)
    group.add_argument("--file-timeout", metavar="S", type=float,
                       help="seconds per file block (2.0; a CMOS backup may need more)", **d)
    group.add_argument("--retries", metavar="N", type=int, help="retries of a read (2); writes never", **d)
    group.add_argument("--encoding", metavar="E", help="controller text encoding (cp932)", **d)
    group.add_argument("--max-in-flight", metavar="N", type=int, help="requests in flight (1)", **d)
    arm = parser.add_argument_group("safety (read-only unless armed)")
    arm.add_argument("--allow-writes", action="store_true", help="allow variable, I/O and file writes", **d)
    arm.add_argument("--allow-control", action="store_true",
                     help="allow reset, hold, servo, cycle, job select/start, pendant message", **d)


def _json_option(parser: argparse.ArgumentParser, default: Any = False) -> None:
    parser.add_argument("--json", action="store_true", default=default, help="machine-readable output")


def _yes_option(parser: argparse.ArgumentParser, default: Any = False) -> None:
    parser.add_argument("-y", "--yes", action="store_true", default=default,
                        help="do not ask for confirmation on a terminal (scripts never are asked)")


def build_parser(argv: Sequence[str] = ()) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog=PROG, description="Terminal pendant monitor and scripting tool for Yaskawa Motoman "
        "controllers over HSES (UDP 10040/10041). Without a subcommand it opens the monitor.")
    _connection_options(parser, None)
    app = parser.add_argument_group("monitor")
    app.add_argument("--demo", action="store_true", help="run a simulated controller in-process")
    app.add_argument("--interval", metavar="S", type=float, help="poll interval in seconds (0.5)")
    app.add_argument("--theme", metavar="T", help="Textual theme (textual-dark)")
    app.add_argument("--no-mouse", action="store_true", default=None, help="do not capture the mouse")
    app.add_argument("--download-dir", metavar="DIR", help="default folder for downloads")
    app.add_argument("--log-dir", metavar="DIR", help="folder of the audit log")
    app.add_argument("--print-config", action="store_true", help="print each setting and its source")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    S = argparse.SUPPRESS

    def command(name: str, help_text: str) -> argparse.ArgumentParser:
        p = sub.add_parser(name, help=help_text, description=help_text)
        _connection_options(p, S)
        return p

    p = command("status", "read the status bits (mode, cycle, running, servo, hold, alarm)")
    _json_option(p)
    p = command("alarms", "active alarms, or the alarm history")
    p.add_argument("--history", action="store_true", help="show the alarm history")
    p.add_argument("--category", choices=["major", "minor", "user_system", "user", "offline", "all"],
                   default="all", help="history class (all)")
    p.add_argument("--count", type=int, default=10, help="entries per history class (10)")
    _json_option(p)
    p = command("job", "the executing job: name, line, step, speed override")
    p.add_argument("--task", type=int, default=0, help="task number (0 = master)")
    _json_option(p)
    p = command("position", "current position, pulses and cartesian (base frame)")
    p.add_argument("--group", default="R1", help="control group (R1, B1, S1, ...)")
    _json_option(p)
    p = command("system", "model, software version, axes, hour meters, temperatures")
    _json_option(p)
    p = command("read", "read variables, registers, I/O bytes: B000 B010-B019 D005 S000 P001 M000 IO1001")
    p.add_argument("addresses", nargs="+", metavar="ADDRESS")
    _json_option(p)
    p = command("write", "write variables/registers/network inputs (needs --allow-writes): B005=3 R002=1.5")
    p.add_argument("assignments", nargs="+", metavar="ADDRESS=VALUE")
    _json_option(p)
    _yes_option(p)
    p = command("files", "list, download, upload or delete controller files")
    fsub = p.add_subparsers(dest="files_command", metavar="ACTION", required=True)
    q = fsub.add_parser("ls", help="list files matching PATTERN (*.JBI)")
    q.add_argument("pattern", nargs="?", default="*.JBI")
    _json_option(q)
    q = fsub.add_parser("get", help="download NAME into DEST (folder or file; default: download dir)")
    q.add_argument("name")
    q.add_argument("dest", nargs="?")
    q.add_argument("--overwrite", action="store_true", help="replace an existing local file")
    _json_option(q)
    q = fsub.add_parser("put", help="upload FILE (needs --allow-writes)")
    q.add_argument("file")
    q.add_argument("--name", help="name on the controller (default: the file's name)")
    _json_option(q)
    _yes_option(q)
    q = fsub.add_parser("rm", help="delete NAME on the controller (needs --allow-writes)")
    q.add_argument("name")
    _json_option(q)
    _yes_option(q)
    for q in fsub.choices.values():
        _connection_options(q, S)
    p = command("backup", "download every matching file into DIR with a MANIFEST.json")
    p.add_argument("dir")
    p.add_argument("--pattern", default="*.JBI", help="file pattern (*.JBI)")
    p.add_argument("--overwrite", action="store_true", help="replace files already in DIR")
    p.add_argument("--cmos", action="store_true",
                   help="also save the batch CMOS backup CMOSBK.BIN (auto-backup device RAMDISK)")
    p.add_argument("--cmos-timeout", metavar="S", type=float, default=600.0,
                   help="seconds to wait for the controller to build the CMOS backup (600)")
    _json_option(p)
    p = command("control", "control commands (needs --allow-control)")
    _json_option(p)  # before the action (control -y servo off) as well as after it
    _yes_option(p)
    csub = p.add_subparsers(dest="action", metavar="ACTION", required=True)
    csub.add_parser("reset", help="alarm reset")
    csub.add_parser("cancel", help="error cancel")
    for name in ("hold", "servo"):
        q = csub.add_parser(name, help=f"{name} on or off")
        q.add_argument("state", choices=["on", "off"])
    q = csub.add_parser("cycle", help="STEP / 1 CYCLE / AUTO")
    q.add_argument("cycle", choices=["step", "one", "auto"])
    q = csub.add_parser("select", help="select JOB as the executing job")
    q.add_argument("job")
    q.add_argument("--line", type=int, default=0, help="start line (0)")
    csub.add_parser("start", help="job START")
    q = csub.add_parser("message", help="show TEXT on the pendant")
    q.add_argument("text")
    for q in csub.choices.values():
        _connection_options(q, S)
        _json_option(q, S)
        _yes_option(q, S)

    p = sub.add_parser("sim", help="run the simulated controller standalone",
                       description="Run the simulated controller on UDP.")
    if _first_positional(argv) == "sim":
        from hses_tui.sim import cli as sim_cli  # only when asked: keeps other commands light
        sim_cli.add_arguments(p)
    return parser


def _first_positional(argv: Sequence[str]) -> str | None:
    takes_value = {"--host", "--port", "--file-port", "--profile", "--config", "--timeout",
                   "--file-timeout",
                   "--retries", "--encoding", "--max-in-flight", "--interval", "--theme",
                   "--download-dir", "--log-dir"}
    skip = False
    for arg in argv:
        if skip:
            skip = False
        elif arg in takes_value:
            skip = True
        elif not arg.startswith("-"):
            return arg
    return None


# ============================================================================ output

def jsonable(value: Any) -> Any:
    """Protocol values as plain JSON: Text as its exact decoded text (JSON escapes control
    characters), enums by name, positions with units."""
    if isinstance(value, P.Text):
        return getattr(value, "decoded", value.text)
    if isinstance(value, Enum):
        return value.name
    if isinstance(value, P.Position):
        return {"frame": value.frame.name, "figure": int(value.figure), "tool": value.tool,
                "user_frame": value.user_frame, "extended_figure": value.extended_figure,
                "axes": list(value.axes), "values": list(value.values()),
                "units": [value.unit(i) for i in range(len(value.axes))]}
    if isinstance(value, P.BasePosition):
        return {"frame": value.frame.name if isinstance(value.frame, Enum) else value.frame,
                "axes": list(value.axes), "values": list(value.values())}
    if is_dataclass(value) and not isinstance(value, type):
        return {f.name: jsonable(getattr(value, f.name)) for f in fields(value)}
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, set, frozenset)):
        return [jsonable(v) for v in value]
    if isinstance(value, Path):
        return str(value)
    return value


def format_value(value: Any) -> str:
    """One human-readable cell; controller text is shown literally (the caller never marks it up)."""
    if isinstance(value, P.Text):
        return repr(value.text) if not value.valid else f'"{value.text}"'
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, P.Position):
        values = list(value.values())
        while len(values) > 6 and not values[-1]:  # axes 7/8 are absent on most robots
            values.pop()
        body = " ".join(f"{v:.3f}{value.unit(i)}" if value.frame.cartesian else f"{int(v)}"
                        for i, v in enumerate(values))
        return f"{value.frame.name} tool {value.tool} user {value.user_frame}: {body}"
    if isinstance(value, P.BasePosition):
        return f"{getattr(value.frame, 'name', value.frame)}: " + " ".join(str(a) for a in value.axes)
    return str(value)


_CONTROL = {c: f"\\x{c:02x}" for c in [*range(0x20), *range(0x7F, 0xA0)]}


def literal(text: str) -> str:
    """Controller text made harmless for a terminal: control characters (ESC sequences, bells,
    C1 codes) become visible ``\\xNN`` escapes instead of acting on the screen."""
    return text.translate(_CONTROL)


class Output:
    """Tables for people (rich, imported on first use), JSON for scripts; errors to stderr."""

    def __init__(self, as_json: bool) -> None:
        self.as_json = as_json
        self._console = None

    @property
    def console(self):
        if self._console is None:
            from rich.console import Console
            self._console = Console(highlight=False)
        return self._console

    def json(self, value: Any) -> None:
        print(json.dumps(jsonable(value), indent=2, ensure_ascii=False))

    def table(self, title: str, columns: Sequence[str], rows: Sequence[Sequence[Any]]) -> None:
        from rich.table import Table
        from rich.text import Text
        self.console.print(Text(title, style="bold"))  # above, not wrapped to the table width
        table = Table()
        for column in columns:
            table.add_column(Text(column))
        for row in rows:
            # Text() cells: markup in controller strings is shown, never interpreted.
            table.add_row(*(Text(literal(cell if isinstance(cell, str) else format_value(cell)))
                            for cell in row))
        self.console.print(table)

    def line(self, text: str) -> None:
        if self.as_json:
            return
        from rich.text import Text
        self.console.print(Text(literal(text)))


def error(message: str) -> None:
    print(f"{PROG}: {literal(message)}", file=sys.stderr)


def progress_reporter(label: str, enabled: bool, unit: str = "bytes"):
    """A context manager yielding ``progress(done, total)``: a rich bar on a TTY stderr, else None.

    ``unit`` is "bytes" (a transfer) or "files" (a backup: one bar for the whole run)."""
    import contextlib

    @contextlib.contextmanager
    def bar():
        if not enabled or not sys.stderr.isatty():
            yield None
            return
        from rich.console import Console
        from rich.markup import escape
        from rich.progress import (BarColumn, DownloadColumn, MofNCompleteColumn, Progress,
                                   TextColumn, TransferSpeedColumn)
        counter = (DownloadColumn(), TransferSpeedColumn()) if unit == "bytes" else (
            MofNCompleteColumn(),)
        with Progress(TextColumn("{task.description}"), BarColumn(), *counter,
                      console=Console(stderr=True), transient=True) as prog:
            task = prog.add_task(escape(label), total=None)  # names shown literally

            def update(done: int, total: int | None, label: str | None = None) -> None:
                prog.update(task, completed=done, total=total,
                            **({"description": escape(label)} if label else {}))
            yield update
    return bar()


# ============================================================================ commands

def _addresses(texts: Sequence[str]) -> list[tuple[P.VarType, int, int]]:
    out = []
    for text in texts:
        if "-" in text:
            out.append(P.parse_range(text))
        else:
            address = P.parse_address(text)
            out.append((address.var, address.index, 1))
    return out


def _label(var: P.VarType, index: int) -> str:
    return str(P.Address(var, index))


async def cmd_status(client: HSESClient, args, out: Output) -> int:
    status = await client.read_status()
    cycle = status.cycle.label if status.cycle else "?"
    summary = {"mode": status.mode.value, "cycle": cycle, "command_remote": status.command_remote,
               "running": status.running, "servo_on": status.servo_on, "hold": status.hold,
               "hold_sources": list(status.hold_sources), "alarm": status.alarm,
               "error": status.error, "bits": status.bits(), "data1": status.data1,
               "data2": status.data2}
    if out.as_json:
        out.json(summary)
    else:
        out.table(f"Status of {client.address}", ["bit", "state"],
                  [(name, "ON" if on else "off") for name, on in status.bits().items()])
        holds = ", ".join(status.hold_sources) or "none"
        out.line(f"{status.mode.value}  {cycle}  {'RUNNING' if status.running else 'stopped'}  "
                 f"servo {'ON' if status.servo_on else 'OFF'}  hold: {holds}"
                 f"{'  ALARM' if status.alarm else ''}{'  ERROR' if status.error else ''}")
    return EXIT_OK


def _alarm_row(alarm: P.Alarm) -> list[str]:
    return [str(alarm.code), str(alarm.data), str(alarm.type), alarm.time.text, alarm.name.text]


async def cmd_alarms(client: HSESClient, args, out: Output) -> int:
    if not args.history:
        alarms = await client.read_active_alarms()
        if out.as_json:
            out.json({"active": alarms})
        elif alarms:
            out.table("Active alarms", ["code", "sub code", "type", "time", "name"],
                      [_alarm_row(a) for a in alarms])
        else:
            out.line("No active alarms.")
        return EXIT_OK
    if args.count < 1 or args.count > 100:
        raise UsageError("--count is 1-100")
    names = ["major", "minor", "user_system", "user", "offline"]
    chosen = names if args.category == "all" else [args.category]
    history: dict[str, list] = {}
    for name in chosen:
        category = P.AlarmCategory[name.upper()]
        history[name] = await client.read_alarm_history(category, args.count)
    if out.as_json:
        out.json({"history": history})
        return EXIT_OK
    for name, alarms in history.items():
        if alarms:
            out.table(f"Alarm history: {name}", ["#", "code", "sub code", "type", "time", "name"],
                      [[str(i)] + _alarm_row(a) for i, a in enumerate(alarms, 1)])
        else:
            out.line(f"Alarm history: {name}: empty")
    return EXIT_OK


async def cmd_job(client: HSESClient, args, out: Output) -> int:
    job = await client.read_job(args.task)
    if out.as_json:
        out.json({"task": args.task, "name": job.name, "line": job.line, "step": job.step,
                  "speed_override_percent": job.speed_override_percent})
    else:
        out.table(f"Executing job (task {args.task})", ["item", "value"],
                  [("job", job.name.text), ("line", str(job.line)), ("step", str(job.step)),
                   ("speed override", f"{job.speed_override_percent:.2f} %")])
    return EXIT_OK


async def cmd_position(client: HSESClient, args, out: Output) -> int:
    group = args.group.upper()
    pulse = await client.read_position(group)
    names = (await client.read_axis_config(group)).names
    cartesian = None
    if group.startswith("R"):
        cartesian = await client.read_position(group, cartesian=True)
    if out.as_json:
        out.json({"group": group, "axis_names": list(names), "pulse": pulse,
                  "cartesian": cartesian})
        return EXIT_OK
    rows = []
    cart_names = ("X", "Y", "Z", "Rx", "Ry", "Rz", "Re", "-")
    pulses = pulse.values()
    cart = cartesian.values() if cartesian else ()
    for i in range(8):
        name = names[i] if i < len(names) else ""
        if not name and (i >= len(cart) or not cart[i]) and not pulses[i]:
            continue
        c = f"{cart_names[i]} {cart[i]:.3f} {cartesian.unit(i)}" if cartesian and i < 6 else ""
        rows.append((name or str(i + 1), str(int(pulses[i])), c))
    out.table(f"Position of {group}", ["axis", "pulse", "cartesian (base)"], rows)
    if cartesian:
        out.line(f"figure {int(cartesian.figure)} ({cartesian.figure.describe()}), tool "
                 f"{cartesian.tool}, user frame {cartesian.user_frame}")
    return EXIT_OK


async def cmd_system(client: HSESClient, args, out: Output) -> int:
    info = await client.detect()
    hours: dict[str, Any] = {}
    for instance, label in ((1, "control power on"), (10, "servo power on"), (110, "playback"),
                            (210, "motion")):
        try:
            t = await client.read_management_time(instance)
        except P.ControllerError:
            continue
        hours[label] = {"since": t.start.text, "elapsed": t.elapsed.text}
    temperatures: dict[str, Any] = {}
    robot = next((g for g in info.axes if g.startswith("R")), None)
    if robot and info.supports("encoder_temperature"):
        values = (await client.read_encoder_temperature(robot)).values
        temperatures["encoder"] = list(values[:len(info.axes[robot])])
    if info.supports("converter_temperature"):
        temperatures["converter"] = [(await client.read_converter_temperature(1)).celsius]
    if out.as_json:
        out.json({"controller": info.as_dict(), "management_time": hours,
                  "temperatures": temperatures})
        return EXIT_OK
    rows = [("model", info.model), ("software", info.software_version),
            ("parameters", info.parameter_version), ("family (guess)", info.family),
            ("S variables", f"{info.s_width} bytes"),
            ("optional commands", ", ".join(sorted(info.optional)) or "none")]
    rows += [(f"axes {g}", " ".join(a)) for g, a in info.axes.items()]
    rows += [(f"{k}", f"{v['elapsed']} since {v['since']}") for k, v in hours.items()]
    rows += [(f"{k} temperature", " ".join(f"{t} °C" for t in v))
             for k, v in temperatures.items()]
    out.table(f"System {client.address}", ["item", "value"], rows)
    return EXIT_OK


async def cmd_read(client: HSESClient, args, out: Output) -> int:
    targets = _addresses(args.addresses)
    if any(var is P.VarType.S for var, _, _ in targets):
        await client.probe_s_width()
    values: dict[str, Any] = {}
    for var, start, count in targets:
        if count == 1:
            got = [await client.read_variable(var, start)]
        else:
            got = await client.read_range(var, start, count)
        for i, value in enumerate(got):
            values[_label(var, start + i)] = value
    if out.as_json:
        out.json(values)
    else:
        out.table(f"Values from {client.address}", ["address", "value"],
                  [(name, _io_cell(v) if name.startswith("IO") else format_value(v))
                   for name, v in values.items()])
    return EXIT_OK


def _io_cell(value: int) -> str:
    """An I/O byte as its 8 signals, highest first (bit 0 = lowest signal number, §5.9)."""
    return f"{value}  signals 8..1: {value:08b}"


def _parse_assignments(texts: Sequence[str], client: HSESClient) -> list[tuple[P.VarType, int, Any]]:
    parsed = []
    for text in texts:
        if "=" not in text:
            raise UsageError(f"{text!r}: write ADDRESS=VALUE, e.g. B005=3")
        name, _, raw = text.partition("=")
        address = P.parse_address(name.strip())
        if address.var.positional:
            raise UsageError(f"{address}: position variables are edited in the app, axis by axis")
        value = address.var.parse_value(raw, client.config.encoding, client.s_width)
        parsed.append((address.var, address.index, value))
    return parsed


async def cmd_write(client: HSESClient, args, out: Output) -> int:
    if any(P.parse_address(a.partition("=")[0].strip()).var is P.VarType.S
           for a in args.assignments if "=" in a):
        await client.probe_s_width()  # a read: the S width decides what fits
    # Every value validated, and every request built, before anything is written.
    parsed = _parse_assignments(args.assignments, client)
    s_width, encoding = client.s_width, client.config.encoding
    ops = [P.write_variable(var, index, value, s_width=s_width, encoding=encoding)
           for var, index, value in parsed]
    old = [await client.read_variable(var, index) for var, index, _ in parsed]
    report = []
    status = EXIT_OK
    try:
        for (var, index, value), op, before in zip(parsed, ops, old):
            await client.execute(op)
            after = await client.read_variable(var, index)
            verified = after == var.normalize(value, s_width, encoding)
            report.append({"address": _label(var, index), "old": before, "new": after,
                           "verified": verified})
            if not verified:
                status = EXIT_REFUSED
    except BaseException:
        done = ", ".join(r["address"] for r in report) or "none"
        error(f"stopped after a failure; already written and verified: {done}")
        raise
    if out.as_json:
        out.json(report)
    else:
        out.table(f"Written to {client.address}", ["address", "old", "new", "verified"],
                  [(r["address"], format_value(r["old"]), format_value(r["new"]),
                    "yes" if r["verified"] else "NO: read-back differs") for r in report])
    return status


async def cmd_files(client: HSESClient, args, out: Output, settings: Settings) -> int:
    action = args.files_command
    if action == "ls":
        listing = await client.list_files(args.pattern)
        for name in listing.refused:
            error(f"warning: refused a file name from the controller: {name}")
        if out.as_json:
            out.json({"files": list(listing), "refused": list(listing.refused)})
        else:
            for name in listing:
                out.line(name)
        return EXIT_OK
    if action == "get":
        dest = Path(args.dest) if args.dest else settings.download_dir
        if args.dest and args.dest.endswith(("/", os.sep)) and not dest.is_dir():
            raise LocalFileError(f"the folder {args.dest} does not exist; nothing was downloaded")
        with progress_reporter(f"get {args.name}", True) as progress:
            path = await client.download(args.name, dest, progress, overwrite=args.overwrite)
        data = path.read_bytes()
        result = {"name": args.name, "path": str(path), "size": len(data),
                  "sha256": hashlib.sha256(data).hexdigest()}
        out.json(result) if out.as_json else out.line(f"{args.name} -> {path} ({len(data)} bytes)")
        return EXIT_OK
    if action == "put":
        source = Path(args.file)
        with progress_reporter(f"put {source.name}", True) as progress:
            name = await client.upload(source, args.name, progress)
        out.json({"name": name, "source": str(source)}) if out.as_json else out.line(
            f"{source} -> {name} on {client.config.host}")
        return EXIT_OK
    await client.delete(args.name)
    out.json({"deleted": args.name}) if out.as_json else out.line(f"deleted {args.name}")
    return EXIT_OK


async def cmd_backup(client: HSESClient, args, out: Output) -> int:
    folder = Path(args.dir)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise LocalFileError(f"cannot create {folder}: {exc.strerror or exc}") from None
    listing = await client.list_files(args.pattern)
    entries, failed = [], []
    for name in listing.refused:
        failed.append({"name": name, "error": "refused: not a safe file name"})
        error(f"refused a file name from the controller: {name}")
    with progress_reporter(f"backup {args.pattern}", True, unit="files") as progress:
        lost: Unreachable | None = None
        for number, name in enumerate(listing):
            if progress:
                progress(number, len(listing), f"backup {name}")
            if lost is not None:  # the controller is gone: do not wait out every file
                failed.append({"name": name, "error": "not attempted: the controller stopped "
                               "answering"})
                continue
            try:
                path = await client.download(name, folder, overwrite=args.overwrite)
            except (P.ControllerError, TransferError, P.InvalidRequest, Unreachable) as exc:
                failed.append({"name": name, "error": str(exc)})
                error(f"{name}: {exc}")
                if isinstance(exc, Unreachable):
                    lost = exc
                continue
            data = path.read_bytes()
            entries.append({"name": name, "size": len(data),
                            "sha256": hashlib.sha256(data).hexdigest()})
    if args.cmos and not lost:
        if not args.cmos_timeout > 0:
            raise UsageError("--cmos-timeout must be a positive number of seconds")
        with progress_reporter("CMOS backup", True) as progress:
            try:
                path = await client.download_cmos_backup(folder, progress, args.overwrite,
                                                         args.cmos_timeout)
            except (P.ControllerError, TransferError, Unreachable) as exc:
                failed.append({"name": "CMOSBK.BIN", "error": str(exc)})
                error(f"CMOSBK.BIN: {exc}")
            else:
                data = path.read_bytes()
                entries.append({"name": path.name, "size": len(data),
                                "sha256": hashlib.sha256(data).hexdigest()})
    identity: dict[str, Any] = {"host": client.config.host, "port": client.config.robot_port,
                                "file_port": client.config.file_port}
    try:
        if lost is not None:
            raise lost  # no point asking a controller that stopped answering
        system = await client.read_system_info(11)
        identity.update(model=system.model.text, software_version=system.software_version.text)
    except (P.ControllerError, Unreachable):
        pass  # the files are what matters; identity beyond the address is a bonus
    manifest = {"controller": identity,
                "time": time.strftime("%Y-%m-%dT%H:%M:%S%z"), "pattern": args.pattern,
                "files": entries, "failed": failed}
    from hses_tui.client.files import write_atomically
    write_atomically(folder / "MANIFEST.json",
                     json.dumps(manifest, indent=2, ensure_ascii=False).encode("utf-8"),
                     overwrite=True)
    if out.as_json:
        out.json(manifest)
    else:
        out.line(f"{len(entries)} file(s) saved in {folder}, {len(failed)} failed; "
                 f"manifest {folder / 'MANIFEST.json'}")
    if lost is not None:
        return EXIT_UNREACHABLE
    return EXIT_REFUSED if failed else EXIT_OK


async def cmd_control(client: HSESClient, args, out: Output) -> int:
    action = args.action
    if action == "reset":
        await client.alarm_reset()
    elif action == "cancel":
        await client.error_cancel()
    elif action == "hold":
        await client.set_hold(args.state == "on")
    elif action == "servo":
        await client.set_servo(args.state == "on")
    elif action == "cycle":
        await client.set_cycle(args.cycle)
    elif action == "select":
        await client.select_job(args.job, args.line)
    elif action == "start":
        await client.start_job()
    else:
        await client.show_message(args.text)
    out.json({"done": action}) if out.as_json else out.line(f"{action}: done")
    return EXIT_OK


COMMANDS: dict[str, Callable] = {
    "status": cmd_status, "alarms": cmd_alarms, "job": cmd_job, "position": cmd_position,
    "system": cmd_system, "read": cmd_read, "write": cmd_write, "backup": cmd_backup,
    "control": cmd_control,
}


# ============================================================================ running

def _precheck(args, settings: Settings) -> None:
    """Refusals that need no network: nothing is sent when one of these fails."""
    if not settings.host:
        raise UsageError("give the controller with --host H (or --profile NAME, or HSES_TUI_HOST)")
    command = args.command
    wants_writes = command == "write" or (command == "files" and args.files_command in ("put", "rm"))
    if wants_writes and not settings.allow_writes:
        raise NotPermitted(f"{command}: writes are refused without --allow-writes. Nothing was sent.")
    if command == "control" and not settings.allow_control:
        raise NotPermitted("control: control commands are refused without --allow-control. "
                           "Nothing was sent.")
    if command == "write":
        for text in args.assignments:  # syntax and type checks before the network is touched
            name, eq, raw = text.partition("=")
            if not eq:
                raise UsageError(f"{text!r}: write ADDRESS=VALUE, e.g. B005=3")
            address = P.parse_address(name.strip())
            if address.var.positional:
                raise UsageError(f"{address}: position variables are edited in the app, axis by axis")
            address.var.parse_value(raw, settings.encoding, 32)
    if command == "read":
        _addresses(args.addresses)
    if wants_writes or command == "control":
        _confirm(args, settings)


def _what_changes(args) -> str:
    if args.command == "write":
        return "write " + ", ".join(args.assignments)
    if args.command == "files":
        return f"upload {args.file}" if args.files_command == "put" else f"delete {args.name}"
    detail = {"hold": getattr(args, "state", ""), "servo": getattr(args, "state", ""),
              "cycle": getattr(args, "cycle", ""), "select": getattr(args, "job", ""),
              "message": repr(getattr(args, "text", ""))}.get(args.action, "")
    return f"{args.action} {detail}".strip()


def _confirm(args, settings: Settings) -> None:
    """On a terminal, a change is confirmed first (team rule: a switch *and* a confirmation).
    Scripts (stdin not a terminal) and ``--yes`` rely on the --allow-* switch alone."""
    if getattr(args, "yes", False) or not sys.stdin.isatty():
        return
    where = f"{settings.name or settings.host} ({settings.host}:{settings.robot_port})"
    sys.stderr.write(f"{_what_changes(args)} on {where}? [y/N] ")  # stdout stays for --json
    sys.stderr.flush()
    answer = sys.stdin.readline()
    if answer.strip().lower() not in ("y", "yes"):
        raise UsageError("not confirmed; nothing was sent")


async def _run_command(args, settings: Settings, out: Output) -> int:
    client = HSESClient(settings.client_config(), settings.permissions())
    try:
        await client.open()
    except OSError as exc:
        raise Unreachable(f"cannot reach {settings.host}: {exc.strerror or exc}") from None
    try:
        if args.command == "files":
            return await cmd_files(client, args, out, settings)
        return await COMMANDS[args.command](client, args, out)
    finally:
        await client.close()


def _open_app(settings: Settings) -> int:
    if not settings.host and not settings.demo:
        raise UsageError("give the controller with --host H, --profile NAME, or try --demo")
    try:
        from hses_tui.tui import run_app
    except ImportError as exc:
        error(f"the terminal monitor is not available in this installation ({exc}). "
              "The scripting commands work: see hses-tui --help.")
        return EXIT_REFUSED
    return int(run_app(settings) or 0)


class _hangup_is_an_interrupt:
    """SIGHUP / SIGTERM (terminal closed, kill) end a command like Ctrl-C does, so that cleanup
    runs (a download's temporary file is removed) instead of the process vanishing mid-write."""

    def __enter__(self) -> None:
        import signal
        self._saved = {}
        if threading_is_main():
            for name in ("SIGHUP", "SIGTERM"):
                number = getattr(signal, name, None)
                if number is not None:
                    self._saved[number] = signal.signal(number, self._interrupt)

    @staticmethod
    def _interrupt(signum, frame) -> None:
        raise KeyboardInterrupt

    def __exit__(self, *exc: object) -> None:
        import signal
        for number, handler in self._saved.items():
            signal.signal(number, handler)


def threading_is_main() -> bool:
    import threading
    return threading.current_thread() is threading.main_thread()


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``hses-tui`` and ``python -m hses_tui``; returns the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        parser = build_parser(argv)
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: --help (0) or a usage error (2)
        return int(exc.code or 0) if isinstance(exc.code, int) else EXIT_USAGE
    except ImportError as exc:
        error(f"the simulator is not available in this installation ({exc})")
        return EXIT_REFUSED
    if args.command == "sim":
        from hses_tui.sim import cli as sim_cli
        try:
            return int(sim_cli.run(args) or 0)
        except KeyboardInterrupt:
            return 130
    out = Output(getattr(args, "json", False))
    try:
        settings = load_settings(args, os.environ)
        if args.command is None:
            if args.print_config:
                print(describe(settings))
                return EXIT_OK
            return _open_app(settings)
        _precheck(args, settings)
        with _hangup_is_an_interrupt():
            return asyncio.run(_run_command(args, settings, out))
    except KeyboardInterrupt:
        error("interrupted; nothing partial was left behind")
        return 130
    except BrokenPipeError:
        # `hses-tui files ls | head`: the reader left. Silence the final flush as well.
        try:
            sys.stdout = open(os.devnull, "w")
        except OSError:
            pass
        return EXIT_OK
    except (ConfigError, UsageError, NotPermitted, LocalFileError) as exc:
        error(str(exc))
        return EXIT_USAGE
    except P.InvalidRequest as exc:
        error(f"invalid: {exc}. Nothing was sent.")
        return EXIT_USAGE
    except P.ControllerError as exc:
        error(str(exc))
        return EXIT_REFUSED
    except OutcomeUnknown as exc:
        error(f"OUTCOME UNKNOWN: {exc}")
        return EXIT_UNREACHABLE
    except (Unreachable, TransferError) as exc:
        prefix = "OUTCOME UNKNOWN: " if getattr(exc, "outcome_unknown", False) else ""
        error(f"{prefix}{exc}")
        return EXIT_UNREACHABLE
    except P.ProtocolError as exc:
        error(f"the controller's answer could not be understood: {exc}")
        return EXIT_UNREACHABLE
    except Exception as exc:  # a bug: say so in one line; the traceback only when asked for
        if os.environ.get("HSES_TUI_DEBUG"):
            raise
        error(f"internal error: {type(exc).__name__}: {exc}. Please report it; set "
              "HSES_TUI_DEBUG=1 to see the traceback.")
        return EXIT_INTERNAL


if __name__ == "__main__":
    raise SystemExit(main())
