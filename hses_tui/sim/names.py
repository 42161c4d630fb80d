"""The name files a controller keeps: IONAME.DAT, EXIONAME.DAT, VARNAME.DAT (shared/hses/FILES.md).

Laid out as FILES.md describes them (sections, 4 names a line, ``N  0,0,NAME`` entries, CRLF, in
the pendant encoding), sized to the model's I/O areas and the cell's variable counts, with a few
Shift-JIS names (full- and half-width katakana, kanji) as Japanese-language cells have. The two
middle numbers of a VARNAME.DAT entry have no known meaning [?]: 0,0 here.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .state import ControllerState

CRLF = "\r\n"

# (Japanese name, ASCII name for a cell whose pendant encoding cannot write it)
_IN = ["WORK PRESENT", "CLAMP CLOSED", "DOOR CLOSED", ("ワーク検出", "WORK DETECT"),
       ("ｸﾗﾝﾌﾟ開", "CLAMP OPEN"), "", "'SPARE", "GAS OK", "WIRE OK", ("安全柵閉", "FENCE CLOSED")]
_OUT = ["CLAMP", "TORCH CLEAN", "CYCLE DONE", ("溶接完了", "WELD DONE"), ("ｱﾗｰﾑ ﾗﾝﾌﾟ", "ALARM BUZZER"),
        "", "", "CONVEYOR RUN"]
_EXIN = ["EXT START", "EXT HOLD", ("外部起動", "EXT SERVO ON"), "SAFETY MAT"]
_EXOUT = ["RUN LAMP", "ALARM LAMP", ("運転中", "IN OPERATION")]
_VARIABLES = {
    "B": {0: "CYCLE_MODE", 1: ("ｶｳﾝﾀ", "COUNTER"), 10: "PART_COUNT"},
    "I": {0: "WELD_CURRENT", 1: ("溶接電圧", "WELD_VOLTAGE")},
    "D": {0: "PARTS_MADE", 1: "SHIFT_TOTAL"},
    "R": {2: "WIRE_SPEED"},
    "S": {0: "CELL_NAME", 1: ("品番", "PART_NO")},
    "P": {0: "HOME_POS", 1: "PICK_APPROACH"},
    "BP": {0: "TRACK_HOME"},
    "EX": {0: "POSITIONER_0"},
}


def _pick(name: str | tuple[str, str], encoding: str) -> str:
    if isinstance(name, str):
        return name
    try:
        name[0].encode(encoding)
        return name[0]
    except (UnicodeEncodeError, LookupError):
        return name[1]


def _signal_lines(names: list, bytes_in_area: int, encoding: str) -> list[str]:
    """An I/O section: one line per 4 signals of the area, named ones first (FILES.md)."""
    fields = [_pick(n, encoding) for n in names]
    fields += [""] * (bytes_in_area * 8 - len(fields))
    return [",".join(fields[i:i + 4]) for i in range(0, len(fields), 4)]


def _area_bytes(state: "ControllerState", name: str) -> int:
    area = next((a for a in state.profile.io_areas if a.name == name), None)
    return area.last - area.first + 1 if area else 0


def ioname_file(state: "ControllerState") -> bytes:
    enc = state.encoding
    lines = ["/IONAME", "//IN", *_signal_lines(_IN, _area_bytes(state, "general input"), enc),
             "//OUT", *_signal_lines(_OUT, _area_bytes(state, "general output"), enc)]
    return (CRLF.join(lines) + CRLF).encode(enc)


def exioname_file(state: "ControllerState") -> bytes:
    enc = state.encoding
    lines = ["/EXIONAME", "//EXIN", *_signal_lines(_EXIN, _area_bytes(state, "external input"), enc),
             "//EXOUT", *_signal_lines(_EXOUT, _area_bytes(state, "external output"), enc)]
    return (CRLF.join(lines) + CRLF).encode(enc)


def varname_file(state: "ControllerState") -> bytes:
    enc = state.encoding
    counts = {"B": len(state.b), "I": len(state.i), "D": len(state.d), "R": len(state.r),
              "S": len(state.s), "P": len(state.p), "BP": len(state.bp), "EX": len(state.ex)}
    lines = ["/VARNAME"]
    for var, count in counts.items():
        lines.append(f"///{var}")
        named = _VARIABLES.get(var, {})
        lines += [f"{n}  0,0,{_pick(named[n], enc) if n in named else ''}" for n in range(count)]
    return (CRLF.join(lines) + CRLF).encode(enc)


def seed_name_files(state: "ControllerState") -> None:
    """Put the three name files in the controller's file store."""
    state.files.put("IONAME.DAT", ioname_file(state))
    state.files.put("EXIONAME.DAT", exioname_file(state))
    state.files.put("VARNAME.DAT", varname_file(state))
