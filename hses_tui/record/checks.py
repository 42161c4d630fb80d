"""What a recorded field may hold: a recording is a file from anywhere (hand-edited, damaged,
made by another tool), so every field is checked before replay or an export uses it. A field
that fails is not known in that round (``None``), never a guess."""

from __future__ import annotations

import math
from typing import Any

_FRAMES = {0, 16, 17, 18, 19}  # §4.2 data types


def _int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and -2**63 <= v < 2**63


def _ints(v: Any, n: int) -> bool:
    return isinstance(v, list) and len(v) == n and all(_int(x) for x in v)


def _str(v: Any) -> bool:
    return isinstance(v, str) and len(v) <= 4096


def _status(v: Any) -> bool:
    return _ints(v, 2) and all(0 <= x < 2**32 for x in v)


def _job(v: Any) -> bool:
    return (isinstance(v, dict) and _str(v.get("name")) and _int(v.get("line"))
            and _int(v.get("step")) and _int(v.get("speed")))


def _alarm(v: Any) -> bool:
    return (isinstance(v, dict) and _int(v.get("code")) and _int(v.get("sub", 0))
            and _int(v.get("type", 0)) and _str(v.get("time", "")) and _str(v.get("name", ""))
            and (v.get("info") is None or _str(v.get("info"))))


def _alarms(v: Any) -> bool:
    return isinstance(v, list) and len(v) <= 16 and all(_alarm(a) for a in v)


def _position(v: Any) -> bool:
    return _ints(v, 13) and v[0] in _FRAMES and all(-2**31 <= x < 2**32 for x in v)


def _torque(v: Any) -> bool:
    return _ints(v, 8)


def _number(v: Any) -> bool:
    return (_int(v) or isinstance(v, float)) and not isinstance(v, bool) and math.isfinite(v)


def _value(v: Any) -> bool:
    if v is None or _number(v) or _str(v):
        return True
    if isinstance(v, dict) and v.keys() == {"value", "non_finite"}:
        return v["value"] is None and v["non_finite"] in ("NaN", "Infinity", "-Infinity")
    if isinstance(v, dict) and len(v) == 1:
        if "position" in v:
            return _position(v["position"])
        if "base" in v:
            return _ints(v["base"], 9)
    return False


def _values(v: Any) -> bool:
    return isinstance(v, dict) and len(v) <= 10_000 and all(_str(k) and _value(x) for k, x in v.items())


CHECKS = {"status": _status, "job": _job, "alarms": _alarms, "pulse": _position,
          "cartesian": _position, "torque": _torque, "values": _values, "link": _str,
          "rtt_ms": lambda v: _number(v) and v >= 0, "lost": _str}


def checked(changes: dict[str, Any]) -> tuple[dict[str, Any], int]:
    """(the fields that pass, each failing one as None; unknown keys dropped), and how many failed."""
    out: dict[str, Any] = {}
    bad = 0
    for key, value in changes.items():
        check = CHECKS.get(key)
        if check is None:
            continue
        if value is None or check(value):
            out[key] = value
        else:
            out[key] = None
            bad += 1
    return out, bad


__all__ = ["CHECKS", "checked"]


def checked_header(header: dict[str, Any]) -> dict[str, Any]:
    """The header's fields the replay and the export use, each checked (a bad one gets its default)."""
    import re

    from hses_tui import protocol as P

    out = dict(header)
    for key in ("controller", "host"):
        out[key] = header[key][:200] if _str(header.get(key)) else ""
    interval = header.get("interval")
    out["interval"] = float(interval) if _number(interval) and 0.01 <= interval <= 3600 else 0.5
    snapshot = header.get("snapshot_s")
    out["snapshot_s"] = float(snapshot) if _number(snapshot) and 0 < snapshot <= 3600 else 10.0
    from hses_tui.protocol.text import check_encoding
    try:
        out["encoding"] = check_encoding(str(header.get("encoding", "cp932")))
    except (P.InvalidRequest, LookupError, ValueError):
        out["encoding"] = "cp932"
    group = header.get("group")
    out["group"] = group if _str(group) and re.fullmatch(r"[RBS][0-9]{1,2}", group) else "R1"
    watch = []
    for w in header.get("watch", []) if isinstance(header.get("watch"), list) else []:
        if not isinstance(w, dict) or not _str(w.get("address")):
            continue
        try:
            P.parse_address(w["address"])
        except P.InvalidRequest:
            continue
        entry = {"address": w["address"]}
        if _str(w.get("name")):
            entry["name"] = w["name"][:200]
        watch.append(entry)
    out["watch"] = watch
    return out
