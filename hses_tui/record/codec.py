"""Protocol values as the recording stores them (plain JSON), and back.

A recording keeps what the controller answered, not how a screen drew it: status as its two data
words (PROTOCOL.md §5.3), positions as the 13 words of §4.2, torque as the 8 raw int32 of §5.8,
controller text as its exact decoding (JSON escapes control characters; whoever prints it makes
it visible, never raw). ``None`` means "not known in this round" (no answer, or refused).
"""

from __future__ import annotations

import math
from typing import Any

from hses_tui import protocol as P
from hses_tui.jsonsafe import non_finite

#: The fields of one round, in the order a CSV export lists them.
FIELDS = ("link", "rtt_ms", "status", "job", "alarms", "pulse", "cartesian", "torque", "values")


def text_of(value: Any) -> str:
    return value.text if isinstance(value, P.Text) else str(value)


def status_out(status: P.Status | None) -> list[int] | None:
    return None if status is None else [status.data1, status.data2]


def status_in(words: Any) -> P.Status | None:
    return None if words is None else P.Status(int(words[0]), int(words[1]))


def job_out(job: P.JobInfo | None) -> dict | None:
    if job is None:
        return None
    return {"name": job.name.text, "line": job.line, "step": job.step,
            "speed": job.speed_override_raw}


def job_in(data: Any, encoding: str) -> P.JobInfo | None:
    if data is None:
        return None
    return P.JobInfo(_text(data["name"], encoding), int(data["line"]), int(data["step"]),
                     int(data["speed"]))


def alarm_out(alarm: P.Alarm) -> dict:
    out = {"code": alarm.code, "sub": alarm.data, "type": alarm.type, "time": alarm.time.text,
           "name": alarm.name.text}
    if alarm.sub_code_info is not None:
        out["info"] = alarm.sub_code_info.text
    return out


def alarm_in(data: dict, encoding: str) -> P.Alarm:
    info = data.get("info")
    return P.Alarm(int(data["code"]), int(data.get("sub", 0)), int(data.get("type", 0)),
                   _text(data.get("time", ""), encoding), _text(data.get("name", ""), encoding),
                   None if info is None else _text(info, encoding))


def alarms_out(alarms: list[P.Alarm] | None) -> list[dict] | None:
    return None if alarms is None else [alarm_out(a) for a in alarms if not a.empty]


def alarms_in(data: Any, encoding: str) -> list[P.Alarm] | None:
    return None if data is None else [alarm_in(a, encoding) for a in data]


def position_out(position: P.Position | None) -> list[int] | None:
    """The 13 words of a position record (§4.2): frame, figure, tool, user frame, extended figure,
    eight axes in raw counts."""
    if position is None:
        return None
    return [int(position.frame), int(position.figure), position.tool, position.user_frame,
            position.extended_figure, *position.axes]


def position_in(words: Any) -> P.Position | None:
    if words is None:
        return None
    return P.Position(P.Frame(words[0]), tuple(words[5:13]), P.Figure(words[1]), words[2],
                      words[3], words[4])


def axes_out(values: P.AxisValues | None) -> list[int] | None:
    return None if values is None else list(values.values)


def axes_in(values: Any) -> P.AxisValues | None:
    return None if values is None else P.AxisValues(tuple(int(v) for v in values))


def value_out(value: Any) -> Any:
    """A watched variable: numbers as they are, S text as its decoding, P/BP/EX as their words."""
    if isinstance(value, P.Text):
        return value.text
    if isinstance(value, P.Position):
        return {"position": position_out(value)}
    if isinstance(value, P.BasePosition):
        return {"base": [int(value.frame), *value.axes]}
    if isinstance(value, float) and not math.isfinite(value):
        return non_finite(value)  # an R variable can hold one; JSON cannot (jsonsafe.py)
    return value


def value_shown(value: Any) -> str:
    """A recorded value as one cell of text for a terminal or a spreadsheet (never raw control
    characters: the same visible symbols as the app, PROTOCOL.md §4.1)."""
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, str):
        return P.Text(value.encode("utf-8", "replace"), "utf-8").shown
    if isinstance(value, dict) and "position" in value:
        return " ".join(str(a) for a in value["position"][5:])
    if isinstance(value, dict) and "base" in value:
        return " ".join(str(a) for a in value["base"][1:])
    if isinstance(value, dict) and "non_finite" in value:
        return str(value["non_finite"])
    return str(value)


def _text(text: str, encoding: str) -> P.Text:
    # The exact decoding re-encoded in the controller's encoding; replacement marks stay marks.
    try:
        return P.Text(text.encode(encoding), encoding)
    except (UnicodeEncodeError, LookupError):
        return P.Text(text.encode("utf-8", "replace"), "utf-8")


__all__ = ["FIELDS", "status_out", "status_in", "job_out", "job_in", "alarms_out", "alarms_in",
           "position_out", "position_in", "axes_out", "axes_in", "value_out", "value_shown",
           "text_of"]
