"""The monitor's fleet view from the command line: ``--host A --host B``, ``--fleet NAME``, ``--demo N``.

    hses-tui --host 192.168.10.31 --host 192.168.10.32:10050
    hses-tui --fleet line1            # [fleet.line1] controllers = ["cell3", "cell4"]
    hses-tui --demo 8                 # eight simulated controllers in this process

Arming is for one controller at a time, inside the app (the command palette of the controller
opened, with a confirmation): ``--allow-writes`` / ``--allow-control`` would arm them all, so they
are refused with a fleet. ``--record`` records one controller, so it is refused too.
"""

from __future__ import annotations

import types
from typing import Any, Mapping

from .exits import EXIT_REFUSED, UsageError
from .output import error

MAX_DEMO = 256


def normalise(args: Any) -> list[str]:
    """``--host`` repeated before the subcommand (cli/parser.py): the hosts of the fleet view are
    returned (``args.host`` then None); one host stays ``args.host``. Also ``--demo N``:
    ``args.demo`` becomes True/None (a setting) and ``args.demo_count`` N."""
    hosts = list(getattr(args, "fleet_hosts", None) or [])
    many: list[str] = []
    if len(hosts) > 1 and getattr(args, "host", None) == hosts[0]:  # not replaced after the subcommand
        many, args.host = hosts, None
    count = getattr(args, "demo", None)
    if isinstance(count, int) and not isinstance(count, bool):
        args.demo_count = count
        args.demo = True if count >= 1 else None
        if count < 1 or count > MAX_DEMO:
            raise UsageError(f"--demo {count}: give 1 to {MAX_DEMO} simulated controllers")
    else:
        args.demo_count = 1 if count else 0
    host = getattr(args, "host", None)
    if isinstance(host, str) and not many:  # one controller given as H:PORT, as the fleet takes it
        from .hosts import split_host

        name, port = split_host(host)
        if port is not None:
            args.host = name
            if getattr(args, "port", None) is None:  # an explicit --port wins
                args.port = port
    return many


def wanted(args: Any, hosts: list[str]) -> bool:
    """True when the monitor should open the fleet view."""
    return bool(hosts) or bool(getattr(args, "fleet", None)) or getattr(args, "demo_count", 0) > 1


def settings_of(args: Any, hosts: list[str], environ: Mapping[str, str]) -> list[Any]:
    """One Settings per controller, named after its profile (``--fleet``) or its host."""
    from hses_tui.config import load_fleet, load_settings

    from .hosts import split_host as _split_host

    for flag in ("allow_writes", "allow_control"):
        if getattr(args, flag, False):
            raise UsageError(f"--{flag.replace('_', '-')} would arm every controller of the fleet; arm "
                             "the one you open from its command palette (ctrl+p), one at a time")
    if getattr(args, "record", None):
        raise UsageError("--record records one controller; open it alone with --host or --profile")
    fleet = getattr(args, "fleet", None)
    if fleet and (hosts or getattr(args, "profile", None) or getattr(args, "demo_count", 0) > 1):
        raise UsageError("give the controllers either with --host (repeated), --fleet NAME or --demo N, "
                         "not together")
    base = {k: v for k, v in vars(args).items() if k not in ("host", "demo")}
    if fleet:
        return load_fleet(fleet, types.SimpleNamespace(**base), environ)
    if not hosts:  # --demo N: the command line's settings, aimed at the simulators later
        return [load_settings(types.SimpleNamespace(**base), environ)]
    if getattr(args, "profile", None):
        raise UsageError("--profile names one controller; with several --host give each one's "
                         "address, or define a [fleet.NAME] in the config file")
    out = []
    for text in hosts:
        host, port = _split_host(text)
        one = dict(base, host=host, profile=None)
        if port is not None:
            one["port"] = port
        settings = load_settings(types.SimpleNamespace(**one), environ)
        settings.name = text
        out.append(settings)
    names = [s.name for s in out]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise UsageError(f"{', '.join(twice)} is given twice; each controller once")
    return out


def open_fleet(args: Any, hosts: list[str], environ: Mapping[str, str]) -> int:
    """Open the fleet view; returns the exit status."""
    settings = settings_of(args, hosts, environ)
    try:
        from hses_tui.tui import run_fleet
    except ImportError as exc:
        error(f"the terminal monitor is not available in this installation ({exc}). "
              "The scripting commands work: see hses-tui --help.")
        return EXIT_REFUSED
    demo = getattr(args, "demo_count", 0) if not hosts and not getattr(args, "fleet", None) else 0
    return int(run_fleet(settings, demo=demo) or 0)
