"""The hostile-text mode (``SimConfig.hostile_text``): every text field the controller serves carries
terminal control sequences, as a compromised controller, or anything between it and the app, could
send. The app must show them only as visible symbols (protocol/text.py); the reliability and pty
tests check the bytes it writes.

Each field gets what fits in it (PROTOCOL.md §4.1: fixed widths, cut at the first NUL): ESC c
(reset the terminal), OSC 0 / 2 (set the window title), OSC 52 (write the clipboard), CSI (clear,
blink), C0 (BEL, BS, CR, LF, SO), DEL, C1 (CSI U+009B, OSC U+009D, NEL U+0085), bidi overrides and
isolates (U+202E, U+2066, U+2069), zero-width characters (U+200B, U+FEFF) and the line and paragraph
separators (U+2028, U+2029). C1 and bidi need an encoding that can carry them (utf-8, latin-1 for
C1); in cp932 what has no byte form becomes "?".
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .state import ControllerState

#: The sequences, each with a marker of visible letters right after it: found raw in what the app
#: writes, the marker says which field leaked; shown, it says that the field was drawn.
ALARM_NAME = "\x1b]0;PWNTITLE\x07AL\u202eRM\x9b2J"
ALARM_SUB = "\x1bcPWNSUB\u2028"
ALARM_DATA = "\x1b]52;c;UFdO\x07PWNCLIP\u2066x\u2069\x9d0;T\x07"
ALARM_TIME = "2024/05/\x1b[2J14\x0e"
JOB = "\x1b[5mPWNJOB\u202e\x08\r"
AXES = ("\x1bcS", "\x9bL", "\u202eU", "\x07\x0eR", "\x1b]0", "\u200bB", "\u2028T", "\x7fE")
CARTESIAN_AXES = ("\x1bcX", "\x9dY", "\u2066Z", "\ufeffW", "\x85P", "\u2029R", "\x1b[2", "\x1b[H")
SOFTWARE = "YAS\x1b]2;PWNSYS\x07"
MODEL = "GP\u202e8\x9b5m"
PARAMETER = "\x1bc1.0"
METER_START = "2019\x1b]0;PWN\x07"
S_VARIABLE = "\x1b]2;PWNSVAR\x07\u202e\x9b\x1bc\n\u200b"
#: A signal's and a variable's name in the name files (FILES.md: no comma, no line break in one).
IO_NAME = "\x1b]0;PWNIO\x07\u202eWORK"
VAR_NAME = "\x1b]2;PWNVAR\x07\x9bPART"
FILES = ("PWN\x1b[2J.JBI", "RLO\u202eIBJ.EXE", "C1\x9b1m.JBI", "ZW\u200bSP.JBI", "DOT\u2024JBI",
         "SL\u2215ASH.JBI")


def _raw(state: "ControllerState", text: str) -> bytes:
    return text.encode(state.encoding, errors="replace")


def seed_hostile_text(state: "ControllerState") -> None:
    """Put the sequences above into every text field: alarms (active and history, with sub-code
    strings), job names of every task, axis names of every group, system information, hour meters,
    S variables, file names and a name in IONAME.DAT and VARNAME.DAT."""
    raw = lambda text: _raw(state, text)  # noqa: E731
    for records in (state.alarms, *state.history.values()):
        for rec in records:
            rec.name, rec.sub_info, rec.sub_data = raw(ALARM_NAME), raw(ALARM_SUB), raw(ALARM_DATA)
            rec.time = raw(ALARM_TIME)
    state.raise_alarm(4100, raw(ALARM_NAME), data=3, type=3, time=raw(ALARM_TIME), sub_info=raw(ALARM_SUB),
                      sub_data=raw(ALARM_DATA))
    for task in state.tasks:
        task.job = raw(JOB)
    for group in state.groups:
        group.names_served = ([raw(n) for n in AXES], [raw(n) for n in CARTESIAN_AXES])
    for instance, (software, model, parameter) in list(state.system_info.items()):
        state.system_info[instance] = (raw(SOFTWARE), raw(MODEL) if model else b"", raw(PARAMETER))
    for meter in state.management.values():
        meter.start = raw(METER_START)
    for index in range(len(state.s)):
        state.s[index] = raw(S_VARIABLE)[:32]
    for name in FILES:
        state.files.put(raw(name), b"/JOB\r\n//NAME X\r\nNOP\r\nEND\r\n")
    for file, plain, hostile in (("IONAME.DAT", "WORK PRESENT", IO_NAME), ("VARNAME.DAT", "PART_COUNT", VAR_NAME)):
        data = state.files.get(file)
        if data is not None:  # the name files (sim/names.py): one name each made hostile
            state.files.put(file, data.replace(plain.encode(state.encoding), raw(hostile)))
