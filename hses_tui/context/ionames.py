"""IONAME.DAT / EXIONAME.DAT: the controller's I/O signal names (shared/hses/FILES.md, [I]).

Sections start with a ``/`` line (``//IN``, ``//OUT``, ``//EXIN``, ``//EXOUT``); inside one, each
line holds up to 4 comma-separated names and names are numbered in file order:
index = line × 4 + field, group = index // 8 + 1, bit = index % 8, logical = base + group × 10 + bit.

The parser is tolerant: what it does not know is skipped, and any problem becomes a warning; it
never raises (a parse problem must never break a screen or a command).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .signals import Signal

#: Logical number of the first signal of each section, minus 10 (FILES.md).
SECTION_BASES = {"IN": 0, "OUT": 10000, "EXIN": 20000, "EXOUT": 30000}
NAMES_PER_LINE = 4


@dataclass
class IONames:
    """What one file gave: signal -> name (exact decoded text), and what was skipped and why."""

    signals: dict[Signal, str] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)


def decode_lines(data: bytes | str, encoding: str, warnings: list[str]) -> list[str]:
    """Text lines of a controller file (CRLF or LF); undecodable bytes become U+FFFD with a warning."""
    if isinstance(data, bytes):
        text = data.decode(encoding, errors="replace")
        if "\ufffd" in text and b"\xef\xbf\xbd" not in data:
            warnings.append(f"some bytes are not valid {encoding}; they are shown as \ufffd")
    else:
        text = data
    return text.replace("\r\n", "\n").replace("\r", "\n").split("\n")


def section_name(line: str) -> str:
    """The name of a ``/`` line: what follows the slashes up to white space (``///B`` -> ``B``)."""
    rest = line.lstrip("/")
    return rest.split(None, 1)[0].upper() if rest.strip() else ""


def parse_ioname(data: bytes | str, encoding: str = "cp932") -> IONames:
    result = IONames()
    try:
        _parse(decode_lines(data, encoding, result.warnings), result)
    except Exception as exc:  # tolerant by contract: a bug here must not break a screen
        result.warnings.append(f"stopped reading the file: {type(exc).__name__}: {exc}")
    return result


def _parse(lines: list[str], result: IONames) -> None:
    base: int | None = None
    row = 0
    for number, line in enumerate(lines, 1):
        if line.startswith("/"):
            name = section_name(line)
            if not name:
                continue  # a header line
            base = SECTION_BASES.get(name)
            row = 0
            continue
        if base is None:
            continue
        fields_ = line.split(",")
        if len(fields_) > NAMES_PER_LINE:
            result.warnings.append(f"line {number}: {len(fields_)} names, at most "
                                   f"{NAMES_PER_LINE}; the extra ones are skipped")
        for column, text in enumerate(fields_[:NAMES_PER_LINE]):
            text = text.strip()
            if not text:
                continue
            index = row * NAMES_PER_LINE + column
            logical = base + (index // 8 + 1) * 10 + index % 8
            if logical > 99999:
                result.warnings.append(f"line {number}: beyond the last signal number; skipped")
                break
            result.signals[Signal(logical)] = text
        row += 1
