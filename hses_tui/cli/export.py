"""``hses-tui export``: serve /metrics for Prometheus from one or more controllers (hses_tui.export).

    hses-tui export --host 192.168.10.31 --host 192.168.10.32     # 127.0.0.1:9108
    hses-tui export --fleet line1 --listen 0.0.0.0:9108 --interval 2

Read-only: there is no --allow-writes here, and one given before the subcommand is refused.
Exit status: 0 when stopped (Ctrl-C, SIGTERM), 2 for a usage or config problem (nothing was
sent), 3 when a controller's address does not resolve. Nothing heavy is imported until it runs.
"""

from __future__ import annotations

import argparse
import asyncio
import signal
import sys
import types
from typing import Any, Mapping

from .exits import EXIT_OK, EXIT_UNREACHABLE, EXIT_USAGE, UsageError
from .hosts import split_host as _split_host
from .output import error

DEFAULT_INTERVAL = 1.0  # the exporter's own default: Prometheus rarely scrapes faster than 1 s
HELP = "serve /metrics for Prometheus (read-only) from one or more controllers"


def add_command(sub: Any) -> None:
    p = sub.add_parser("export", help=HELP, description=HELP + ". Binds to localhost unless "
                       "--listen says otherwise. See docs/EXPORTER.md.")
    S = argparse.SUPPRESS
    which = p.add_argument_group("controllers (one of)")
    which.add_argument("--host", dest="hosts", action="append", metavar="H[:PORT]", default=S,
                       help="a controller (repeat for several); its label is the host")
    which.add_argument("--fleet", metavar="NAME", default=S,
                       help="the profiles of [fleet.NAME] controllers = [...] in the config file")
    which.add_argument("--profile", metavar="NAME", default=S,
                       help="one [controllers.NAME] profile of the config file")
    p.add_argument("--listen", metavar="HOST:PORT", default="127.0.0.1:9108",
                   help="where /metrics is served (127.0.0.1:9108; 0.0.0.0:9108 for every "
                   "interface; port 0 picks a free one)")
    p.add_argument("--interval", metavar="S", type=float, default=S,
                   help=f"seconds between poll rounds of each controller ({DEFAULT_INTERVAL:g})")
    p.add_argument("--watch", metavar="ADDRESS", action="append", default=S,
                   help="a variable or I/O byte to export (D000, B005-B009, M010, IO1001); "
                   "repeatable; replaces the config file's 'watch' list")
    p.add_argument("--no-names", action="store_true", default=S,
                   help="do not download the controllers' name files (IONAME.DAT, VARNAME.DAT...) "
                   "for the name labels")
    link = p.add_argument_group("connection")
    link.add_argument("--port", metavar="P", type=int, default=S, help="robot-control port (10040)")
    link.add_argument("--file-port", metavar="F", type=int, default=S,
                      help="file-control port (10041)")
    link.add_argument("--config", metavar="FILE", default=S, help="config file")
    link.add_argument("--timeout", metavar="S", type=float, default=S,
                      help="seconds per request (0.5)")
    link.add_argument("--retries", metavar="N", type=int, default=S,
                      help="retries of a read (2)")
    link.add_argument("--encoding", metavar="E", default=S, help="controller text encoding (cp932)")


def parse_listen(text: str) -> tuple[str, int]:
    """``127.0.0.1:9108``, ``[::1]:9108``, ``0.0.0.0:9108``; the host is required (no silent
    binding to every interface)."""
    host, sep, port = text.strip().rpartition(":")
    if host.startswith("[") and host.endswith("]"):
        host = host[1:-1]
    if not sep or not host or not port.isdigit() or not 0 <= int(port) <= 65535:
        raise UsageError(f"--listen {text!r}: give HOST:PORT, e.g. 127.0.0.1:9108 "
                         "(0.0.0.0:9108 to serve on every interface)")
    return host, int(port)


def _targets(args: Any, environ: Mapping[str, str]) -> list[Any]:
    """One Target per controller, from --fleet, --host (repeatable) or a profile."""
    from hses_tui.config import load_fleet, load_settings
    from hses_tui.export import Target, parse_watch

    hosts = list(getattr(args, "hosts", None) or [])
    if getattr(args, "host", None):  # given before the subcommand
        hosts.insert(0, args.host)
    fleet = getattr(args, "fleet", None)
    if fleet and (hosts or getattr(args, "profile", None)):
        raise UsageError("give the controllers either with --host (and --profile) or with "
                         "--fleet NAME, not both")
    base = {k: v for k, v in vars(args).items() if k not in ("hosts", "host")}
    if fleet:
        settings = load_fleet(fleet, types.SimpleNamespace(**base), environ)
    elif hosts:
        settings = []
        for text in hosts:
            host, port = _split_host(text)
            one = dict(base, host=host, **({"port": port} if port is not None else {}))
            s = load_settings(types.SimpleNamespace(**one), environ)
            s.name = host if port is None else f"{host}:{port}"  # the controller label
            settings.append(s)
    else:  # --profile NAME, the config's default profile, or HSES_TUI_HOST
        settings = [load_settings(types.SimpleNamespace(**base), environ)]
        if not settings[0].host:
            raise UsageError("give the controllers with --host H (repeatable), --profile NAME "
                             "or --fleet NAME")
    targets = []
    for s in settings:
        if s.sources.get("interval", "default") == "default":
            s.interval = DEFAULT_INTERVAL
        try:
            watch = parse_watch(s.watch)
        except Exception as exc:
            raise UsageError(f"{s.name}: {exc}") from None
        targets.append(Target(s.name or s.host, s.client_config(), watch, s.interval,
                              s.names_file))
    names = [t.name for t in targets]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise UsageError(f"{', '.join(twice)} is given twice; each controller once")
    return targets


async def _serve(targets: list[Any], listen: tuple[str, int], names: bool) -> int:
    from hses_tui.client import Unreachable
    from hses_tui.export import Exporter

    exporter = Exporter(targets, listen=listen, names=names)
    try:
        await exporter.start()
    except Unreachable as exc:
        error(str(exc))
        return EXIT_UNREACHABLE
    except OSError as exc:
        host, port = listen
        error(f"cannot serve on {host}:{port}: {exc.strerror or exc}. Choose another address "
              "with --listen HOST:PORT.")
        return EXIT_USAGE
    stop = asyncio.Event()
    loop = asyncio.get_running_loop()
    for name in ("SIGINT", "SIGTERM", "SIGHUP"):
        number = getattr(signal, name, None)
        if number is not None:
            try:
                loop.add_signal_handler(number, stop.set)
            except (NotImplementedError, RuntimeError):  # no signal handlers on this loop
                pass
    names = ", ".join(t.name for t in targets[:5]) + (" ..." if len(targets) > 5 else "")
    every = sorted({t.interval for t in targets})
    print(f"serving {exporter.url} for {len(targets)} controller(s) ({names}), polling every "
          f"{'/'.join(f'{i:g}' for i in every)} s; read-only", flush=True)
    try:
        await stop.wait()
    finally:
        await exporter.close()
    print("stopped", flush=True)
    return EXIT_OK


def run(args: Any, environ: Mapping[str, str]) -> int:
    """The ``export`` command from parsed arguments; returns the exit status."""
    from hses_tui.config import ConfigError

    try:
        if getattr(args, "allow_writes", False) or getattr(args, "allow_control", False):
            raise UsageError("export is read-only: it never writes or sends control commands; "
                             "drop --allow-writes / --allow-control")
        listen = parse_listen(args.listen)
        targets = _targets(args, environ)
    except (ConfigError, UsageError) as exc:
        error(str(exc))
        return EXIT_USAGE
    try:
        return asyncio.run(_serve(targets, listen, not getattr(args, "no_names", False)))
    except KeyboardInterrupt:
        return EXIT_OK
    finally:
        sys.stdout.flush()
