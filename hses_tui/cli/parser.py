"""The argument parser of ``hses-tui``: options before and after the subcommand."""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any, Callable, Sequence

from .exits import PROG


def terminal_columns() -> int:
    """``shutil.get_terminal_size().columns``: $COLUMNS when a positive number, else the width of
    the terminal on stdout, else 80."""
    try:
        columns = int(os.environ["COLUMNS"])
    except (KeyError, ValueError):
        columns = 0
    if columns > 0:
        return columns
    try:
        return os.get_terminal_size(sys.__stdout__.fileno()).columns or 80
    except (AttributeError, ValueError, OSError):
        return 80


class _Formatter(argparse.HelpFormatter):
    """argparse's own layout at the width argparse would take, found without importing shutil:
    argparse makes a formatter for every option it adds, and its first one imports shutil with
    zlib, bz2 and lzma, 2 ms of ``hses-tui status`` (issue 14)."""

    def __init__(self, prog: str, indent_increment: int = 2, max_help_position: int = 24,
                 width: int | None = None) -> None:
        super().__init__(prog, indent_increment, max_help_position,
                         terminal_columns() - 2 if width is None else width)


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser with ``_Formatter``; its subparsers are ``_Parser`` too (argparse
    makes them of the parent's class)."""

    def __init__(self, *args: Any, formatter_class: Any = _Formatter, **kwargs: Any) -> None:
        super().__init__(*args, formatter_class=formatter_class, **kwargs)


class _Hosts(argparse.Action):
    """``--host`` before the subcommand: the first one is ``args.host`` as always; every one given
    is also in ``args.fleet_hosts`` (two or more open the fleet view, cli/fleet.py)."""

    def __call__(self, parser: Any, namespace: Any, values: Any, option_string: Any = None) -> None:
        hosts = list(getattr(namespace, "fleet_hosts", None) or []) + [values]
        namespace.fleet_hosts = hosts
        setattr(namespace, self.dest, hosts[0])


def _connection_options(parser: argparse.ArgumentParser, default: Any) -> None:
    """Options accepted before and after the subcommand (``default`` SUPPRESS on subparsers so a
    missing option there does not hide one given before the subcommand)."""
    d = {"default": default}
    group = parser.add_argument_group("controller")
    if default is None:  # before the subcommand: repeatable, for the monitor's fleet view
        group.add_argument("--host", metavar="H", action=_Hosts,
                           help="controller address (name or IP); repeat it for the fleet view", **d)
    else:
        group.add_argument("--host", metavar="H", help="controller address (name or IP)", **d)
    group.add_argument("--port", metavar="P", type=int, help="robot-control port (10040)", **d)
    group.add_argument("--file-port", metavar="F", type=int, help="file-control port (10041)", **d)
    group.add_argument("--profile", metavar="NAME", help="a [controllers.NAME] entry of the config file", **d)
    group.add_argument("--config", metavar="FILE", help="config file (default: platform config folder)", **d)
    group.add_argument("--timeout", metavar="S", type=float, help="seconds per request (0.5)", **d)
    group.add_argument("--file-timeout", metavar="S", type=float,
                       help="seconds per file block (2.0; a CMOS backup may need more)", **d)
    group.add_argument("--retries", metavar="N", type=int, help="retries of a read (2); writes never", **d)
    group.add_argument("--block-retries", metavar="N", type=int,
                       help="repeats of a lost block or ACK inside a file transfer (4)", **d)
    group.add_argument("--encoding", metavar="E", help="controller text encoding (cp932)", **d)
    group.add_argument("--max-in-flight", metavar="N", type=int, help="requests in flight (1)", **d)
    arm = parser.add_argument_group("safety (read-only unless armed)")
    arm.add_argument("--allow-writes", action="store_true", help="allow variable, I/O and file writes", **d)
    arm.add_argument("--allow-control", action="store_true",
                     help="allow reset, hold, servo, cycle, job select/start, pendant message", **d)


_Factory = Callable[[str, str], argparse.ArgumentParser]  # command(name, help): a subparser


def _json_option(parser: argparse.ArgumentParser, default: Any = False) -> None:
    parser.add_argument("--json", action="store_true", default=default, help="machine-readable output")


def _yes_option(parser: argparse.ArgumentParser, default: Any = False) -> None:
    parser.add_argument("-y", "--yes", action="store_true", default=default,
                        help="do not ask for confirmation on a terminal (scripts never are asked)")


def _status(command: _Factory) -> None:
    p = command("status", "read the status bits (mode, cycle, running, servo, hold, alarm)")
    _json_option(p)


def _alarms(command: _Factory) -> None:
    p = command("alarms", "active alarms, or the alarm history")
    p.add_argument("--history", action="store_true", help="show the alarm history")
    p.add_argument("--category", choices=["major", "minor", "user_system", "user", "offline", "all"],
                   default="all", help="history class (all)")
    p.add_argument("--count", type=int, default=10, help="entries per history class (10)")
    p.add_argument("--csv", action="store_true",
                   help="with --history: every class merged, newest first, as CSV on stdout")
    _json_option(p)


def _job(command: _Factory) -> None:
    p = command("job", "the executing job: name, line, step, speed override")
    p.add_argument("--task", type=int, default=0, help="task number (0 = master)")
    _json_option(p)


def _position(command: _Factory) -> None:
    p = command("position", "current position, pulses and cartesian (base frame)")
    p.add_argument("--group", default="R1", help="control group (R1, B1, S1, ...)")
    _json_option(p)


def _system(command: _Factory) -> None:
    p = command("system", "model, software version, axes, hour meters, temperatures")
    _json_option(p)


def _read(command: _Factory, names: bool = True) -> None:
    p = command("read", "read variables, registers, I/O bytes, signals or names: B000 B010-B019 D005 S000 "
                "P001 M000 IO1001 #20010 PART_COUNT")
    p.add_argument("addresses", nargs="+", metavar="ADDRESS|NAME")
    p.add_argument("--no-names", action="store_true",
                   help="do not read the controller's name files (no names, no file transfers)")
    p.add_argument("--refresh-names", action="store_true",
                   help="download the name files even when every argument is an address (by "
                   "default addresses are decorated from the cached names, and only a name "
                   "makes read download them)")
    if names:
        from .names import add_commands as names_commands
        names_commands(command)  # names (cli/names.py)
    _json_option(p)


def _write(command: _Factory) -> None:
    p = command("write", "write variables/registers/network inputs (needs --allow-writes): B005=3 R002=1.5")
    p.add_argument("assignments", nargs="+", metavar="ADDRESS=VALUE")
    _json_option(p)
    _yes_option(p)


def _files(command: _Factory) -> None:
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
        _connection_options(q, argparse.SUPPRESS)


def _backup(command: _Factory) -> None:
    p = command("backup", "download every matching file into DIR with a MANIFEST.json")
    p.add_argument("dir")
    p.add_argument("--pattern", default="*.JBI", help="file pattern (*.JBI)")
    p.add_argument("--overwrite", action="store_true", help="replace files already in DIR")
    p.add_argument("--cmos", action="store_true",
                   help="also save the batch CMOS backup CMOSBK.BIN (auto-backup device RAMDISK)")
    p.add_argument("--cmos-timeout", metavar="S", type=float, default=600.0,
                   help="seconds to wait for the controller to build the CMOS backup (600)")
    _json_option(p)


def _control(command: _Factory) -> None:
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
    S = argparse.SUPPRESS
    for q in csub.choices.values():
        _connection_options(q, S)
        _json_option(q, S)
        _yes_option(q, S)


# The subcommands that can be parsed alone (each one's options only; see build_parser).
_ALONE: dict[str, Callable[[_Factory], None]] = {
    "status": _status, "alarms": _alarms, "job": _job, "position": _position, "system": _system,
    "read": lambda command: _read(command, names=False), "write": _write, "files": _files,
    "backup": _backup, "control": _control,
}


def build_parser(argv: Sequence[str] = ()) -> argparse.ArgumentParser:
    """The parser of ``hses-tui``. When ``argv`` names one of the commands in ``_ALONE`` plainly
    (``only_command``), only that subcommand is built: every subcommand's options were a tenth
    of ``hses-tui status``'s start-up (issue 14). Otherwise (--help, the monitor, anything
    ambiguous) every subcommand is."""
    parser = _Parser(
        prog=PROG, description="Terminal pendant monitor and scripting tool for Yaskawa Motoman "
        "controllers over HSES (UDP 10040/10041). Without a subcommand it opens the monitor.")
    _connection_options(parser, None)
    app = parser.add_argument_group("monitor")
    app.add_argument("--demo", nargs="?", const=1, type=int, metavar="N",
                     help="run a simulated controller in-process (N > 1: a fleet of N)")
    app.add_argument("--fleet", metavar="NAME", help="the fleet view of [fleet.NAME] in the config file")
    app.add_argument("--interval", metavar="S", type=float, help="poll interval in seconds (0.5)")
    app.add_argument("--theme", metavar="T", help="Textual theme (textual-dark)")
    app.add_argument("--no-mouse", action="store_true", default=None, help="do not capture the mouse")
    app.add_argument("--download-dir", metavar="DIR", help="default folder for downloads")
    app.add_argument("--log-dir", metavar="DIR", help="folder of the audit log")
    app.add_argument("--print-config", action="store_true", help="print each setting and its source")
    app.add_argument("--record", metavar="FILE", help="record every poll round into FILE")
    app.add_argument("--replay", metavar="FILE", help="open a recording instead of a controller")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    S = argparse.SUPPRESS

    def command(name: str, help_text: str) -> argparse.ArgumentParser:
        p = sub.add_parser(name, help=help_text, description=help_text)
        _connection_options(p, S)
        return p

    only = only_command(argv)
    if only is not None:
        _ALONE[only](command)
        return parser
    for build in (_status, _alarms, _job, _position, _system, _read, _write, _files, _backup, _control):
        build(command)

    # record, watch, replay (cli/record.py). Not for a robot-port command: cli/record.py brings
    # the recorder and asyncio with it, a start-up cost `status` does not need (issue 14).
    if _first_positional(argv) not in _ROBOT_PORT_COMMANDS:
        from .record import add_commands as record_commands
        record_commands(command)
        from .export import add_command as export_command
        export_command(sub)  # export (cli/export.py)

    p = sub.add_parser("sim", help="run the simulated controller standalone",
                       description="Run the simulated controller on UDP.")
    if _first_positional(argv) == "sim":
        from hses_tui.sim import (
            cli as sim_cli,  # only when asked: keeps other commands light
        )
        sim_cli.add_arguments(p)
    return parser


_ROBOT_PORT_COMMANDS = frozenset({"status", "alarms", "job", "position", "system", "read", "write",
                                  "control"})


_TAKES_VALUE = frozenset({"--host", "--port", "--file-port", "--profile", "--config", "--timeout",
                          "--file-timeout", "--retries", "--block-retries", "--encoding",
                          "--max-in-flight", "--interval", "--theme", "--download-dir", "--log-dir",
                          "--record", "--replay", "--fleet"})
_FLAGS = frozenset({"--allow-writes", "--allow-control", "--no-mouse", "--print-config"})


def _first_positional(argv: Sequence[str]) -> str | None:
    skip = False
    for arg in argv:
        if skip:
            skip = False
        elif arg in _TAKES_VALUE:
            skip = True
        elif not arg.startswith("-"):
            return arg
    return None


def only_command(argv: Sequence[str]) -> str | None:
    """The subcommand of ``argv`` when it can be parsed alone: one of ``_ALONE``, after options
    spelled out in full. None when anything before it could change what argparse sees (-h, an
    abbreviation such as --ho, --demo's optional value, a typo): then every subcommand is built."""
    skip = False
    for arg in argv:
        if skip:
            skip = False
        elif arg in _TAKES_VALUE:
            skip = True
        elif arg in _FLAGS or (arg.partition("=")[0] in _TAKES_VALUE and "=" in arg):
            continue
        elif arg.startswith("-"):
            return None
        else:
            return arg if arg in _ALONE else None
    return None
