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


def _visible(text: str, length: int | None = None) -> bytes:
    """How the app must draw ``text`` (its first ``length`` characters): as visible symbols."""
    return shown(text)[:length].encode("utf-8")


#: Each text field, and what of it the screen must show (the start of its visible form).
DRAWN = {
    "alarm name": _visible(H.ALARM_NAME, 16),
    "alarm sub-code string": _visible(H.ALARM_SUB, 10),
    "alarm time": _visible(H.ALARM_TIME, 12),
    "job name": _visible(H.JOB, 12),
    "axis name": _visible(H.AXES[0]),
    "cartesian axis name": _visible(H.CARTESIAN_AXES[0]),
    "software version": _visible(H.SOFTWARE, 12),
    "robot model": _visible(H.MODEL),
    "hour meter start": _visible(H.METER_START, 10),
    "S variable": _visible(H.S_VARIABLE, 12),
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


async def hostile_text_app(folder: Path, scale: Scale) -> Row:
    done = ("every text field of every answer (sim hostile_text, utf-8) holds ESC c, OSC 0/2/52, CSI, C0, "
            "DEL, C1, bidi, zero-width, separators; the real app under a pty visits every screen")
    f: dict[str, Any] = {}
    async with simulator(SimConfig(motion=False, hostile_text=True, encoding="utf-8")) as sim:
        async with _app_under_pty(sim, folder, 120, "--encoding", "utf-8") as app:
            await wait_until(lambda: b"LINE" in app.out, 30.0, "the Dashboard was never drawn")
            await _drawn(app, DRAWN["axis name"])
            await _press(app, b"2", DRAWN["alarm name"])
            await _press(app, b"6", b"Hour meter")
            await _drawn(app, DRAWN["hour meter start"])
            await _press(app, b"5", b"Pattern")
            await _drawn(app, DRAWN["refused file name"])
            await _press(app, b"4", b"of 100")
            if await _press(app, b"g", b"ump: 25"):  # the focused field: cursor on its "j"
                os.write(app.fd, b"S000\r")
                await _drawn(app, DRAWN["S variable"])
            os.write(app.fd, b"\x11")  # ctrl+q quits whatever has the focus
            await app.exited("the app did not quit")
        out = bytes(app.out)
    f["bytes written"] = len(out)
    f["raw"] = leaks(out)
    f["fields drawn"] = sorted(what for what, marker in DRAWN.items() if marker in out)
    f["fields not drawn"] = sorted(set(DRAWN) - set(f["fields drawn"]))
    ok = not f["raw"] and not f["fields not drawn"]
    return Row("hostile text (app, pty)", done,
               f"{len(f['fields drawn'])} of {len(DRAWN)} text fields drawn as visible symbols; raw control "
               f"sequences or characters from them in {f['bytes written']} bytes written: "
               f"{sum(f['raw'].values())} {f['raw'] or ''}".rstrip(), ok, f)


SCENARIOS = [hostile_text_app]


async def screen_rows(scale: Scale, folder: Path) -> list[Row]:
    return await run_scenarios(SCENARIOS, scale, folder)
