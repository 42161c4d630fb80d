"""What reaches the operator's screen (issue 10, item 1): a controller whose every text field holds
terminal control sequences (the simulator's hostile-text mode, sim/hostile.py), the real app under a
pty, and the bytes it writes: no sequence and no character from the controller's text may be among
them raw; each field must be drawn, as visible symbols.
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any

from hses_tui.protocol import shown
from hses_tui.sim import SimConfig
from hses_tui.sim import hostile as H

from .common import Deadline, Row, Scale, run_scenarios, simulator, wait_until
from .terminal import _app_under_pty

#: What must never be written: each would act on the operator's terminal.
RAW_SEQUENCES = {
    "ESC c (terminal reset)": b"\x1bc",
    "OSC 0 (window title)": b"\x1b]0;",
    "OSC 2 (window title)": b"\x1b]2;",
    "OSC 52 (clipboard)": b"\x1b]52;",
    "CSI 2J from an alarm time": b"\x1b[2J14",
    "CSI 5m (blink) from a job name": b"\x1b[5mPWN",
    "SO (shift out: line drawing characters)": b"\x0e",
    "BS": b"\x08",
    "DEL": b"\x7f",
}
#: Characters the terminal would act on (C1), or that reorder or hide text (bidi, zero-width,
#: separators). Textual itself never writes them.
RAW_CHARACTERS = re.compile("[\x80-\x9f\u200b-\u200f\u2028-\u202e\u2066-\u2069\ufeff]")
# Textual's own OSC: the pointer shape (OSC 22), ended by BEL. Any other OSC or BEL came from text.
_TEXTUAL_OSC = re.compile(rb"\x1b\]22;[a-z-]*\x07")


def _visible(text: str, encoding: str, length: int | None = None) -> bytes:
    """How the app must draw ``text`` (its first ``length`` characters) served in ``encoding``:
    what survives the encoding ("?" for what it cannot carry), as visible symbols."""
    exact = text.encode(encoding, errors="replace").decode(encoding, errors="replace")
    return shown(exact)[:length].encode("utf-8")


def drawn(encoding: str) -> dict[str, bytes]:
    """Each text field, and what of it the screen must show (the start of its visible form)."""
    return {
        "alarm name": _visible(H.ALARM_NAME, encoding, 16),
        "alarm sub-code string": _visible(H.ALARM_SUB, encoding, 10),
        "alarm time": _visible(H.ALARM_TIME, encoding, 12),
        "job name": _visible(H.JOB, encoding, 12),
        "axis name": _visible(H.AXES[0], "ascii"),  # axis names are ASCII (§5.5)
        "cartesian axis name": _visible(H.CARTESIAN_AXES[0], "ascii"),
        "software version": _visible(H.SOFTWARE, encoding, 12),
        "robot model": _visible(H.MODEL, encoding),
        "hour meter start": _visible(H.METER_START, encoding, 10),
        "S variable": _visible(H.S_VARIABLE, encoding, 12),
        "refused file name": repr(H.FILES[0])[1:12].encode("utf-8"),
    }


def leaks(out: bytes) -> dict[str, int]:
    """What of the controller's text reached the terminal raw: kind -> count."""
    own = _TEXTUAL_OSC.sub(b"", out)
    found = {what: own.count(raw) for what, raw in RAW_SEQUENCES.items() if raw in own}
    if b"\x1b]" in own:
        found["other OSC"] = own.count(b"\x1b]")
    if b"\x07" in own:
        found["BEL"] = own.count(b"\x07")
    characters = RAW_CHARACTERS.findall(out.decode("utf-8", errors="replace"))
    for char in characters:
        key = f"U+{ord(char):04X}"
        found[key] = found.get(key, 0) + 1
    return found


async def _drawn(app: Any, marker: bytes, since: int = 0, timeout: float = 15.0) -> bool:
    """Wait until ``marker`` is among what the app wrote after byte ``since``; False at the deadline
    (a field drawn raw never shows its visible form: the row then says which)."""
    try:
        await wait_until(lambda: marker in app.out[since:], timeout)
    except Deadline:
        return False
    return True


async def _press(app: Any, key: bytes, marker: bytes) -> bool:
    """Send ``key`` and wait until the screen it opens has drawn ``marker``."""
    start = len(app.out)
    os.write(app.fd, key)
    return await _drawn(app, marker, start)


# The focused field: its cursor splits the placeholder's "j" from "ump: ". Only the placeholder's
# start is matched: its example (once "25, D010", now "D010") is the screen's to change.
_FOCUSED_JUMP = re.compile(rb"[^j]ump: ")


async def _focus_jump(app: Any) -> bool:
    """Press g on the Variables screen until its jump field has the focus (a key sent while the
    screen is still being switched to can go to the one before)."""
    for _ in range(3):
        start = len(app.out)
        os.write(app.fd, b"g")
        try:
            await wait_until(lambda: _FOCUSED_JUMP.search(app.out, start) is not None, 5.0)
            return True
        except Deadline:
            continue
    return False


async def _hostile_text(folder: Path, encoding: str) -> Row:
    done = (f"every text field of every answer (sim hostile_text, {encoding}) holds ESC c, OSC 0/2/52, CSI, C0, "
            "DEL, C1, bidi, zero-width, separators; the real app under a pty visits every screen")
    f: dict[str, Any] = {}
    marks = drawn(encoding)
    async with simulator(SimConfig(motion=False, hostile_text=True, encoding=encoding)) as sim:
        async with _app_under_pty(sim, folder, 120, "--encoding", encoding) as app:
            await wait_until(lambda: b"LINE" in app.out, 30.0, "the Dashboard was never drawn")
            await _drawn(app, marks["axis name"])
            await _press(app, b"2", marks["alarm name"])
            await _press(app, b"6", b"Hour meter")
            await _drawn(app, marks["hour meter start"])
            await _press(app, b"5", b"Pattern")
            await _drawn(app, marks["refused file name"])
            await _press(app, b"4", b" of 100")  # the page range: as many rows as fit
            f["jump field focused"] = await _focus_jump(app)  # else the S variable is never asked for
            if f["jump field focused"]:
                os.write(app.fd, b"S000\r")
                await _drawn(app, marks["S variable"])
            os.write(app.fd, b"\x11")  # ctrl+q quits whatever has the focus
            await app.exited("the app did not quit")
        out = bytes(app.out)
    f["bytes written"] = len(out)
    f["raw"] = leaks(out)
    f["fields drawn"] = sorted(what for what, marker in marks.items() if marker in out)
    f["fields not drawn"] = sorted(set(marks) - set(f["fields drawn"]))
    ok = not f["raw"] and not f["fields not drawn"]
    return Row(f"hostile text (app, pty, {encoding})", done,
               f"{len(f['fields drawn'])} of {len(marks)} text fields drawn as visible symbols; raw control "
               f"sequences or characters from them in {f['bytes written']} bytes written: "
               f"{sum(f['raw'].values())} {f['raw'] or ''}".rstrip(), ok, f)


async def hostile_text_app(folder: Path, scale: Scale) -> Row:
    """UTF-8 carries every sequence (C1 and bidi included)."""
    return await _hostile_text(folder, "utf-8")


async def hostile_text_app_cp932(folder: Path, scale: Scale) -> Row:
    """The pendant's own encoding (Shift-JIS): what it cannot carry arrives as "?"."""
    return await _hostile_text(folder, "cp932")


SCENARIOS = [hostile_text_app, hostile_text_app_cp932]


async def screen_rows(scale: Scale, folder: Path) -> list[Row]:
    return await run_scenarios(SCENARIOS, scale, folder)
