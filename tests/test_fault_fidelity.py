"""Unusual but legal controller answers through the real client and app (short forms of the
fault matrix's "unknown status byte" (robot and file port) and "short answers" rows, reliability/fidelity.py)."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from reliability import fidelity  # noqa: E402
from reliability.common import Scale  # noqa: E402

SCALE = Scale.quick()


async def test_an_unknown_status_byte_is_an_answer_never_silence(tmp_path):
    row = await fidelity.unknown_status(tmp_path, SCALE)
    f = row.figures
    assert f["reads: no answer"] == 0 and f["reads: returned a value"] == 0, f
    assert f["writes applied more than once"] == 0 and f["timeouts"] == 0, f
    assert row.ok is True, row.result


async def test_an_unknown_status_byte_on_the_file_port_is_an_answer_never_silence_or_refusal(tmp_path):
    row = await fidelity.unknown_file_status(tmp_path, SCALE)
    f = row.figures
    assert f["said no answer"] == 0 and f["said refused"] == 0 and f["other outcome"] == 0, f
    assert f["requests resent"] == 0 and f["files left on disk"] == 0 and f["timeouts"] == 0, f
    assert row.ok is True, row.result


async def test_short_position_and_torque_answers_are_right_and_absent_axes_unknown(tmp_path):
    row = await fidelity.short_answers(tmp_path, SCALE)
    assert row.figures["wrong values"] == 0 and row.figures["absent axes shown as a number"] == 0
    assert row.ok is True, row.result
