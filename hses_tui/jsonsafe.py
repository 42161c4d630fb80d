"""JSON that every parser accepts and no terminal can be fooled by (``--json`` output, audit.jsonl).

- A controller can send a NaN or an infinity in an R variable: ``json.dumps`` would write ``NaN``,
  which is not JSON. Such a value becomes ``{"value": null, "non_finite": "NaN"}``: null, and a
  flag that says why, so that a script can neither choke on it nor take it for a number.
- ``json.dumps(ensure_ascii=False)`` escapes C0 controls only. DEL, the C1 controls and the
  bidirectional and zero-width characters would reach a terminal raw (a right-to-left override
  in a job name reorders what the operator reads), so they are written as ``\\uXXXX`` escapes too.
"""

from __future__ import annotations

import json
import math
from typing import Any

__all__ = ["UNSAFE", "dumps", "finite", "non_finite"]

#: Characters escaped in JSON text beyond what ``json`` does: DEL, C1, bidi controls, zero-width.
UNSAFE: dict[int, str] = {c: f"\\u{c:04x}" for c in (
    0x7F, *range(0x80, 0xA0), 0x061C, *range(0x200B, 0x2010), *range(0x2028, 0x202F),
    *range(0x2060, 0x2065), *range(0x2066, 0x206A), 0xFEFF)}


def non_finite(value: float) -> dict[str, Any]:
    """The JSON stand-in of a NaN or infinite float."""
    why = "NaN" if math.isnan(value) else "Infinity" if value > 0 else "-Infinity"
    return {"value": None, "non_finite": why}


def finite(value: Any) -> Any:
    """``value`` with every NaN / infinity inside lists, tuples and dicts replaced (see non_finite)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else non_finite(value)
    if isinstance(value, dict):
        return {k: finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite(v) for v in value]
    return value


def dumps(value: Any, **options: Any) -> str:
    """``json.dumps`` of ``finite(value)``, strictly valid (no NaN), with UNSAFE characters escaped."""
    return json.dumps(finite(value), ensure_ascii=False, allow_nan=False, **options).translate(UNSAFE)
