"""What ``watch`` and ``record --watch`` read: addresses (``D010``, ``B000-B003``, ``IO1001``),
single signals (``#20010``, watch only) and the controller's names (``PART_COUNT``), resolved
the way ``read`` resolves them (cli/names.py: IONAME.DAT / VARNAME.DAT, the cache, the config's
``names_file``; ``--no-names`` skips them and their download)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

from hses_tui import protocol as P
from hses_tui.record import Target, read_values

from . import names as names_cli
from .exits import UsageError


def check(texts: Sequence[str]) -> None:
    """The checks that need no network: an address-shaped typo is refused before anything is sent."""
    names_cli.check_read(texts)


@dataclass
class WatchList:
    targets: list[Target] = field(default_factory=list)  # variables, in the order given
    signals: list[Any] = field(default_factory=list)  # context.Signal, watch only
    labels: list[str] = field(default_factory=list)  # every column, in order
    names: dict[str, str] = field(default_factory=dict)  # label -> the controller's name

    def header(self, label: str) -> str:
        """A CSV column: the address, and its name where the controller has one (``D010 PART_COUNT``)."""
        name = self.names.get(label)
        return f"{label} {name}" if name else label

    async def read(self, client: Any) -> dict[str, Any]:
        values = await read_values(client, self.targets) if self.targets else {}
        io: dict[int, int] = {}
        for signal in self.signals:
            if signal.byte not in io:
                io[signal.byte] = await client.read_io(signal.byte)
            values[str(signal)] = io[signal.byte] >> signal.bit & 1
        return {label: values[label] for label in self.labels}


async def resolve(client: Any, texts: Sequence[str], settings: Any, use_names: bool,
                  signals: bool = True, cached_unless_named: bool = False) -> WatchList:
    """The watch list of ``texts``; names looked up on the controller when ``use_names``.

    ``cached_unless_named`` (watch): as ``read``, addresses alone take their names from the
    cached copy, no transfer; only a name among them downloads the name files (watch B010 waited
    out three file-port timeouts before its first line where the file port did not answer)."""
    parsed = names_cli.parse_targets(texts)
    report = None
    if use_names:
        download = not cached_unless_named or any(t.name for t in parsed)
        report = await names_cli.names_report(client, settings, download)
    watch = WatchList()
    for t in names_cli._resolve(parsed, report, client.address):
        if t.signal is not None:
            if not signals:
                raise UsageError(f"{t.text}: a recording keeps I/O bytes; record IO{t.signal.byte:04d}")
            label = str(t.signal)
            watch.signals.append(t.signal)
        else:
            if (t.var, t.start, t.count) not in watch.targets:  # B010 and PART_COUNT: read once
                watch.targets.append((t.var, t.start, t.count))
            label = ""
        for i in range(t.count if t.signal is None else 1):
            one = label or str(P.Address(t.var, t.start + i))
            if one in watch.labels:
                continue
            watch.labels.append(one)
            if report is not None:
                name = _name_of(report, one, t)
                if name:
                    watch.names[one] = name
    return watch


def _name_of(report: Any, label: str, target: Any) -> str:
    if target.signal is not None:
        return report.names.name_of(target.signal) or ""
    address = P.parse_address(label)
    if address.var is P.VarType.IO:
        return ""  # a byte of eight signals: each has its own name (hses-tui names)
    return report.names.name_of(address) or ""


__all__ = ["WatchList", "check", "resolve"]
