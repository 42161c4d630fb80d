"""VARNAME.DAT: the controller's variable names (shared/hses/FILES.md, [I]).

Sections ``///B ///I ///D ///R ///S ///P ///BP ///EX``; each entry line is the variable number,
white space, two comma-separated numbers (meaning unknown [?], kept), a comma and the name:
``^(\\d+)\\s+\\d+,\\d+,(.*)$``. A section ends at the first line that does not match. Tolerant like
``ionames``: unknown sections and lines are skipped, problems are warnings, nothing raises.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from hses_tui.protocol import Address, VarType

from .ionames import decode_lines, section_name

SECTIONS = {"B": VarType.B, "I": VarType.I, "D": VarType.D, "R": VarType.R, "S": VarType.S,
            "P": VarType.P, "BP": VarType.BP, "EX": VarType.EX}
_ENTRY = re.compile(r"^(\d{1,9})\s+(\d{1,9}),(\d{1,9}),(.*)$")  # FILES.md, digits bounded
_MAX_NUMBER = 99999


@dataclass(frozen=True)
class VarNameEntry:
    address: Address
    name: str
    fields: tuple[int, int]  # the two middle numbers, meaning unknown [?]


@dataclass
class VarNames:
    entries: list[VarNameEntry] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)

    @property
    def variables(self) -> dict[Address, str]:
        return {e.address: e.name for e in self.entries if e.name}


def parse_varname(data: bytes | str, encoding: str = "cp932") -> VarNames:
    result = VarNames()
    try:
        _parse(decode_lines(data, encoding, result.warnings), result)
    except Exception as exc:  # tolerant by contract
        result.warnings.append(f"stopped reading the file: {type(exc).__name__}: {exc}")
    return result


def _parse(lines: list[str], result: VarNames) -> None:
    var: VarType | None = None
    for number, line in enumerate(lines, 1):
        if line.startswith("/"):
            name = section_name(line)
            if name:
                var = SECTIONS.get(name)
            continue
        if var is None:
            continue
        match = _ENTRY.match(line.rstrip())
        if not match:
            if line.strip():
                result.warnings.append(f"line {number}: not a {var.prefix} entry; the rest of the "
                                       f"{var.prefix} section is skipped")
            var = None  # FILES.md: a section ends at the first line that does not match
            continue
        index = int(match.group(1))
        if index > _MAX_NUMBER:
            result.warnings.append(f"line {number}: {var.prefix}{index} is out of range; skipped")
            continue
        result.entries.append(VarNameEntry(Address(var, index), match.group(4).strip(),
                                           (int(match.group(2)), int(match.group(3)))))
