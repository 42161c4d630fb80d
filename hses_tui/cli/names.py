"""The controller's own names on the command line: ``names``, ``read`` by name, ``alarms --history --csv``.

``read`` takes addresses (``B010``, ``B010-B019``, ``IO1001``), single signals (``#20010``) and names
(``PART_COUNT``, any case). An argument shaped like an address is always an address: a typo such as
``Q000`` is refused before anything is sent, and a name that looks like an address is reached by
its address. Names come from the controller's IONAME.DAT / EXIONAME.DAT / VARNAME.DAT (downloaded:
reads only), else the cache, else the config's ``names_file`` (hses_tui/context/loading.py);
``--no-names`` skips them (and the downloads).
"""

from __future__ import annotations

import re
import sys
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Sequence

from hses_tui import protocol as P

from .exits import EXIT_OK, EXIT_UNREACHABLE, UsageError
from .output import Output, error, format_value, literal

if TYPE_CHECKING:
    from hses_tui.client import HSESClient
    from hses_tui.config import Settings
    from hses_tui.context import NamesReport, Signal

_ADDRESS_SHAPE = re.compile(r"^(BP|EX|IO|[A-Z])#?\d+$", re.IGNORECASE)
_SIGNAL_SHAPE = re.compile(r"^#\d+$")


def add_commands(command) -> None:
    """The ``names`` subcommand (``command`` is the parser's subcommand factory)."""
    p = command("names", "the controller's I/O signal and variable names (IONAME.DAT, "
                "EXIONAME.DAT, VARNAME.DAT)")
    p.add_argument("--cached", action="store_true",
                   help="show the cached copy (or the config's names_file) without asking the controller")
    p.add_argument("--json", action="store_true", default=False, help="machine-readable output")


def handles(args) -> bool:
    return args.command in ("names", "read") or (args.command == "alarms" and getattr(args, "csv", False))


async def run(client: "HSESClient", args, out: Output, settings: "Settings") -> int:
    if args.command == "names":
        return await cmd_names(client, args, out, settings)
    if args.command == "read":
        return await cmd_read(client, args, out, settings)
    return await cmd_alarm_history_csv(client, args)


# ------------------------------------------------------------------------------------ read
@dataclass(frozen=True)
class _Target:
    text: str
    var: P.VarType | None = None  # a variable range (count 1 for one address)
    start: int = 0
    count: int = 1
    signal: "Signal | None" = None
    name: str = ""  # a name still to look up


def _looks_like_address(text: str) -> bool:
    first, _, last = text.partition("-")
    return bool(_ADDRESS_SHAPE.match(first.strip())) and (
        not last or bool(_ADDRESS_SHAPE.match(last.strip())) or last.strip().isdigit())


def parse_targets(texts: Sequence[str]) -> list[_Target]:
    """Addresses, ranges and signals parsed; anything else kept as a name. InvalidRequest (exit 2,
    nothing sent) for an address-shaped typo."""
    from hses_tui.context import parse_signal
    targets = []
    for text in texts:
        stripped = text.strip()
        if _SIGNAL_SHAPE.match(stripped):
            targets.append(_Target(text, signal=parse_signal(stripped)))
        elif _looks_like_address(stripped):
            var, start, count = P.parse_range(stripped)
            targets.append(_Target(text, var, start, count))
        elif stripped:
            targets.append(_Target(text, name=stripped))
        else:
            raise UsageError("an empty address; give B000, #20010 or a name")
    return targets


def check_read(texts: Sequence[str]) -> None:
    """The checks that need no network (called before anything is sent)."""
    parse_targets(texts)


def read_needs_files(args) -> bool:
    """Whether ``read`` must download the name files: an argument is a name, or --refresh-names.
    Plain addresses and signals are read as they are; their names only decorate, from the cache
    (a script calling ``read B010`` in a loop pays no file transfers: issue 14)."""
    if args.no_names:
        return False
    return args.refresh_names or any(t.name for t in parse_targets(args.addresses))


def _controller_files(client: "HSESClient"):
    from hses_tui.context import ControllerFiles
    return ControllerFiles.of(client.config.host, client.config.robot_port)


async def _load(client: "HSESClient", settings: "Settings") -> "NamesReport":
    from hses_tui.context import load_names
    return await load_names(client, _controller_files(client), settings.names_file)


def _cached(client: "HSESClient", settings: "Settings") -> "NamesReport":
    from hses_tui.context import cached_names
    return cached_names(_controller_files(client), settings.names_file, client.config.encoding)


async def names_report(client: "HSESClient", settings: "Settings", download: bool) -> "NamesReport":
    """The controller's names: downloaded when ``download`` (and where they came from said, if
    not fresh), else the cached copy with no transfer (read and watch of addresses alone)."""
    if not download:
        return _cached(client, settings)
    report = await _load(client, settings)
    _note_where_names_came_from(report)
    return report


def _resolve(targets: list[_Target], report: "NamesReport | None", where: str) -> list[_Target]:
    from hses_tui.context import AmbiguousName, Signal
    resolved = []
    for t in targets:
        if not t.name:
            resolved.append(t)
            continue
        if report is None:
            raise UsageError(f"{t.text!r} is a name: names need the name files (drop --no-names)")
        try:
            found = report.names.lookup(t.name)
        except AmbiguousName as exc:
            raise UsageError(str(exc)) from None
        if found is None:
            raise UsageError(f"{t.text!r} is neither an address (B000, #20010, IO1001) nor a name on "
                             f"{where}; `hses-tui names` lists the names ({report.summary()})")
        if isinstance(found, Signal):
            resolved.append(_Target(t.text, signal=found))
        else:
            resolved.append(_Target(t.text, found.var, found.index, 1))
    return resolved


def _note_where_names_came_from(report: "NamesReport") -> None:
    if not report.fresh:
        # Files with the same source and reason said together: a silent file port gave the one
        # long "file list failed: ... Check ..." three times over, once per name file.
        said: dict[tuple[str, str], list[str]] = {}
        for f in report.files:
            said.setdefault((f.source, f.detail if f.source != "controller" else ""), []).append(f.file)
        error("note: names: " + "; ".join(f"{', '.join(files)} {source}" + (f" ({detail})" if detail else "")
                                          for (source, detail), files in said.items()))
    warned = [f"{f.file} ({len(f.warnings)})" for f in report.files if f.warnings]
    if warned:
        error(f"note: parts of {', '.join(warned)} were skipped; `hses-tui names` shows why")


async def cmd_read(client: "HSESClient", args, out: Output, settings: "Settings") -> int:
    targets = parse_targets(args.addresses)
    report = None if args.no_names else await names_report(client, settings, read_needs_files(args))
    targets = _resolve(targets, report, client.address)
    # B010 and PART_COUNT are one variable: read once (first mention first)
    unique: dict[tuple, _Target] = {}
    for t in targets:
        unique.setdefault((t.var, t.start, t.count, t.signal), t)
    targets = list(unique.values())
    if any(t.var is P.VarType.S for t in targets):
        await client.probe_s_width()
    values: dict[str, Any] = {}
    names: dict[str, str] = {}
    io_bytes: dict[int, int] = {}  # each I/O byte read once, however many of its signals are asked
    for t in targets:
        if t.signal is not None:
            if t.signal.byte not in io_bytes:
                io_bytes[t.signal.byte] = await client.read_io(t.signal.byte)
            values[str(t.signal)] = io_bytes[t.signal.byte] >> t.signal.bit & 1
            if report and report.names.name_of(t.signal):
                names[str(t.signal)] = report.names.name_of(t.signal)
            continue
        if t.count == 1:
            got = [await client.read_variable(t.var, t.start)]
        else:
            got = await client.read_range(t.var, t.start, t.count)
        for i, value in enumerate(got):
            address = P.Address(t.var, t.start + i)
            values[str(address)] = value
            if report:
                names.update(_names_of(report, address))
    if out.as_json:
        document = dict(values)
        if report is not None:  # lower-case keys: never an address
            document["names"] = names
            document["names_from"] = {f.file: f.source for f in report.files}
        out.json(document)
    else:
        rows = []
        for label, value in values.items():
            cell = _io_cell(value) if label.startswith("IO") else format_value(value)
            rows.append((label, _name_cell(label, names), cell))
        out.table(f"Values from {client.address}", ["address", "name", "value"], rows)
    return EXIT_OK


def _names_of(report: "NamesReport", address: P.Address) -> dict[str, str]:
    """The name of a variable, or of each named signal of an I/O byte (``#10010``: ...)."""
    from hses_tui.context import Signal
    if address.var is P.VarType.IO:
        return {str(Signal(address.index * 10 + bit)): name
                for bit, name in enumerate(report.names.byte_names(address.index)) if name}
    name = report.names.name_of(address)
    return {str(address): name} if name else {}


def _name_cell(label: str, names: dict[str, str]) -> str:
    if label.startswith("IO"):
        byte = int(label[2:])
        return "  ".join(f"{bit}:{names[s]}" for bit in range(8)
                         if (s := f"#{byte * 10 + bit:05d}") in names)
    return names.get(label, "")


def _io_cell(value: int) -> str:
    """An I/O byte as its 8 signals, highest first (bit 0 = lowest signal number, §5.9)."""
    return f"{value}  signals 8..1: {value:08b}"


# ----------------------------------------------------------------------------------- names
async def cmd_names(client: "HSESClient", args, out: Output, settings: "Settings") -> int:
    report = _cached(client, settings) if args.cached else await _load(client, settings)
    if out.as_json:
        out.json({"controller": client.address, "files": [f.as_dict() for f in report.files],
                  **report.names.as_dict()})
    else:
        table = report.names.as_dict()
        rows = [(a, n) for a, n in table["variables"].items()] + list(table["signals"].items())
        if rows:
            out.table(f"Names on {client.address}", ["address", "name"], rows)
        else:
            out.line(f"No names for {client.address}.")
        for f in report.files:
            out.line(f"{f.file}: {f.count} names from {f.source} ({f.detail})")
    for f in report.files:
        for warning in f.warnings:
            error(f"{f.file}: {warning}")
    if not args.cached and not report.names and not any(f.confirmed for f in report.files):
        return EXIT_UNREACHABLE  # nothing to show, and the controller did not answer for any file
    return EXIT_OK


# ------------------------------------------------------------------------ alarms --csv
async def cmd_alarm_history_csv(client: "HSESClient", args) -> int:
    from hses_tui.context import history_csv, read_merged_history
    if not args.history:
        raise UsageError("--csv exports the alarm history: add --history")
    if args.json:
        raise UsageError("choose one of --csv and --json")
    if not 1 <= args.count <= 100:
        raise UsageError("--count is 1-100")
    categories = list(P.AlarmCategory) if args.category == "all" else [
        P.AlarmCategory[args.category.upper()]]
    entries = await read_merged_history(client, categories, args.count)
    sys.stdout.write(history_csv(entries, clean=literal))
    sys.stdout.flush()
    return EXIT_OK
