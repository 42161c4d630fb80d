"""Run ``hses-tui``: parse, check what needs no network, confirm changes, run the command or open the app."""

from __future__ import annotations

import os
import sys
from typing import Sequence

from hses_tui import protocol as P  # each protocol module loaded when first used (issue 14)
from hses_tui.client import (
    LocalFileError,
    NotPermitted,
    OutcomeUnknown,
    TransferError,
    Unreachable,
)
from hses_tui.config import ConfigError, Settings, describe, load_settings

from .exits import (
    EXIT_INTERNAL,
    EXIT_OK,
    EXIT_REFUSED,
    EXIT_UNREACHABLE,
    EXIT_USAGE,
    Interrupted,
    UsageError,
)
from .output import Output, error
from .parser import build_parser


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
            try:
                address.var.parse_value(raw, settings.encoding, 32)
            except P.InvalidRequest as exc:
                if address.var is P.VarType.R and "," in raw:  # a decimal comma: say how it is written
                    raise P.InvalidRequest(f"{address}: {exc}: write it with a decimal point, such "
                                           "as 1.5 (not 1,5)") from None
                raise
    if command == "read":
        from . import names as names_cli
        names_cli.check_read(args.addresses)
    if command in ("record", "watch"):
        from . import record as record_cli
        record_cli.check(args)
    if wants_writes or command == "control":
        _confirm(args, settings)


def _what_changes(args) -> str:
    if args.command == "write":
        return "write " + ", ".join(args.assignments)
    if args.command == "files":
        if args.files_command == "put":
            from .commands import named_inside
            return f"upload {args.file}{named_inside(args)}"
        return f"delete {args.name}"
    detail = {"hold": getattr(args, "state", ""), "servo": getattr(args, "state", ""),
              "cycle": getattr(args, "cycle", ""), "select": getattr(args, "job", ""),
              "message": repr(getattr(args, "text", ""))}.get(args.action, "")
    return f"{args.action} {detail}".strip()


def asks(args) -> bool:
    """Whether a change is confirmed on the terminal before it is sent (``_confirm``)."""
    return not getattr(args, "yes", False) and sys.stdin.isatty()


def _confirm(args, settings: Settings) -> None:
    """On a terminal, a change is confirmed first (team rule: a switch *and* a confirmation).
    Scripts (stdin not a terminal) and ``--yes`` rely on the --allow-* switch alone."""
    if not asks(args):
        return
    where = f"{settings.name or settings.host} ({settings.host}:{settings.robot_port})"
    sys.stderr.write(f"{_what_changes(args)} on {where}? [y/N] ")  # stdout stays for --json
    sys.stderr.flush()
    answer = sys.stdin.readline()
    if answer.strip().lower() not in ("y", "yes"):
        raise UsageError("not confirmed; nothing was sent")


# Every command but record and watch runs on the blocking driver (hses_tui/client/blocking.py):
# the same client rules without an event loop, less CPU per request and per block, a shorter
# start-up (issue 14; the file commands: bench/RESULTS.md, file transfers).
_ON_AN_EVENT_LOOP = frozenset({"record", "watch"})


def _names_cli(args):
    """cli/names.py when the command reads or shows names (read, names, alarms --csv), else None:
    the name machinery is no part of ``status``'s start-up."""
    if args.command not in ("read", "names", "alarms"):
        return None
    from . import names as names_cli
    return names_cli if names_cli.handles(args) else None


def _cannot_reach(host: str, exc: OSError) -> Unreachable:
    """Opening the client failed before anything was sent: why, and what to check."""
    import socket

    if isinstance(exc, socket.gaierror):  # the name did not resolve
        return Unreachable(f"cannot reach {host}: the host name is not known ({exc.strerror or exc}). "
                           "Check its spelling, or give the controller's IP address (--host 192.168.255.1).")
    return Unreachable(f"cannot reach {host}: {exc.strerror or exc}. Check the address and the "
                       "network connection to the controller.")


def _blocking(args) -> bool:
    return args.command not in _ON_AN_EVENT_LOOP


def _run_blocking(args, settings: Settings, out: Output, interrupts) -> int:
    from hses_tui.client.blocking import BlockingClient, run

    client = BlockingClient(settings.client_config(), settings.permissions())
    try:
        run(client.open())
    except OSError as exc:
        raise _cannot_reach(settings.host, exc) from None
    interrupts.attach(client)  # a Ctrl-C noted at a safe point is raised before the next read
    try:
        if args.command == "files":
            from .commands import cmd_files
            return run(cmd_files(client, args, out, settings))
        names_cli = _names_cli(args)
        if names_cli is not None:
            return run(names_cli.run(client, args, out, settings))
        from .commands import COMMANDS
        return run(COMMANDS[args.command](client, args, out))
    finally:
        run(client.close())


async def _run_command(args, settings: Settings, out: Output) -> int:
    """record and watch: the asyncio client (their sampling runs on the event loop)."""
    from hses_tui.client import HSESClient

    from . import record as record_cli

    client = HSESClient(settings.client_config(), settings.permissions())
    try:
        await client.open()
    except OSError as exc:
        raise _cannot_reach(settings.host, exc) from None
    try:
        return await record_cli.run(client, args, settings)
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
        # The C module: signal.py builds three IntEnums at import, 3 M instructions of `status`'s
        # start-up (issue 14); _signal.signal is what signal.signal calls, handlers undecorated.
        import _signal as signal
        self._saved = {}
        for name in ("SIGHUP", "SIGTERM"):
            number = getattr(signal, name, None)
            if number is not None:
                try:
                    self._saved[number] = signal.signal(number, self._interrupt)
                except ValueError:  # main() called from another thread: its signals stay as they are
                    break

    @staticmethod
    def _interrupt(signum, frame) -> None:
        raise KeyboardInterrupt

    def __exit__(self, *exc: object) -> None:
        import _signal as signal
        for number, handler in self._saved.items():
            signal.signal(number, handler)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``hses-tui`` and ``python -m hses_tui``; returns the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        parser = build_parser(argv)
        args, extra = parser.parse_known_args(argv)
        if extra and getattr(args, "command", None) == "replay":
            args.fields += extra  # replay FILE --csv --from T job line: fields after the options
        elif extra:
            parser.error(f"unrecognized arguments: {' '.join(extra)}")
    except SystemExit as exc:  # argparse: --help (0) or a usage error (2)
        return int(exc.code or 0) if isinstance(exc.code, int) else EXIT_USAGE
    except ImportError as exc:
        error(f"the simulator is not available in this installation ({exc})")
        return EXIT_REFUSED
    from . import fleet as fleet_cli

    try:
        hosts = fleet_cli.normalise(args)  # --host A --host B, --demo N: the monitor's fleet view
        if hosts and args.command == "export":
            args.hosts = hosts + list(getattr(args, "hosts", None) or [])
        elif hosts and args.command is not None:
            raise UsageError(f"{args.command} works on one controller: give one --host")
    except UsageError as exc:
        error(str(exc))
        return EXIT_USAGE
    if args.command == "sim":
        from hses_tui.sim import cli as sim_cli
        try:
            return int(sim_cli.run(args) or 0)
        except KeyboardInterrupt:
            return 130
    if args.command == "export":
        from .export import run as run_export
        return run_export(args, os.environ)
    out = Output(getattr(args, "json", False))
    try:
        if args.command is None and fleet_cli.wanted(args, hosts) and not args.print_config \
                and not getattr(args, "replay", None):
            return fleet_cli.open_fleet(args, hosts, os.environ)
        settings = load_settings(args, os.environ)
        if args.command is None:
            if args.print_config:
                print(describe(settings))
                return EXIT_OK
            if getattr(args, "replay", None):
                from . import record as record_cli
                return record_cli.open_replay(settings, args.replay)
            return _open_app(settings)
        if args.command == "replay":
            from . import record as record_cli
            return record_cli.cmd_replay(args)  # a file: no controller, nothing sent
        _precheck(args, settings)
        if _blocking(args):
            from .interrupts import DeferredInterrupts
            with DeferredInterrupts() as interrupts:  # SIGINT, SIGTERM, SIGHUP (cli/interrupts.py)
                return _run_blocking(args, settings, out, interrupts)
        with _hangup_is_an_interrupt():
            import asyncio
            return asyncio.run(_run_command(args, settings, out))
    except KeyboardInterrupt as exc:
        if not isinstance(exc, Interrupted):  # else the command has said what became of it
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
