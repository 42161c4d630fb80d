"""Plural answers are decoded in one unpack, and to exactly what one decode per value gives.

The per-value decoder (``VarType.unpack``) is the reference: for every scalar type, count and
value the one-unpack decoder must return the same list, and refuse the same misfits (size, echoed
count) with a ProtocolError. Speed itself is measured in bench/ (issue 14), not asserted here.
"""

from __future__ import annotations

import struct

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hses_tui import protocol as P
from hses_tui.protocol import data as D
from hses_tui.protocol.variables import VarType

SCALARS = {VarType.B: "B", VarType.IO: "B", VarType.I: "h", VarType.M: "H", VarType.D: "i",
           VarType.R: "f"}
LIMITS = {"B": (0, 255), "h": (-32768, 32767), "H": (0, 65535), "i": (-2**31, 2**31 - 1)}


def values_of(code: str):
    if code == "f":
        return st.floats(width=32, allow_nan=False)
    low, high = LIMITS[code]
    return st.integers(low, high)


@st.composite
def plural_answers(draw):
    var = draw(st.sampled_from(sorted(SCALARS, key=lambda v: v.name)))
    code = SCALARS[var]
    count = draw(st.integers(1, var.max_plural()))
    if var.even_counts and count % 2:
        count = count + 1 if count < var.max_plural() else count - 1
    values = draw(st.lists(values_of(code), min_size=count, max_size=count))
    return var, values, struct.pack(f"<I{count}{code}", count, *values)


@settings(max_examples=300, deadline=None)
@given(plural_answers())
def test_one_unpack_gives_what_one_decode_per_value_gives(case) -> None:
    var, values, data = case
    op = P.read_plural(var, 0, len(values))
    reference = D._decode_plural(data, var, len(values), 16, "cp932")
    assert op.decode(data) == reference
    assert reference == [var.unpack(struct.pack(f"<{SCALARS[var]}", v)) for v in values]


@pytest.mark.parametrize("var", sorted(SCALARS, key=lambda v: v.name), ids=lambda v: v.name)
def test_misfits_are_refused_as_before(var: VarType) -> None:
    op = P.read_plural(var, 0, 10)
    width = var.width()
    good = struct.pack("<I", 10) + bytes(10 * width)
    for bad in (good[:-1], good + b"\x00" * width, struct.pack("<I", 8) + good[4:], b""):
        with pytest.raises(P.ProtocolError) as ours:
            op.decode(bad)
        with pytest.raises(P.ProtocolError) as reference:
            D._decode_plural(bad, var, 10, 16, "cp932")
        assert str(ours.value) == str(reference.value)


@pytest.mark.parametrize("var", sorted(SCALARS, key=lambda v: v.name), ids=lambda v: v.name)
def test_a_plural_answer_is_not_decoded_value_by_value(var: VarType, monkeypatch) -> None:
    calls = []
    per_value = VarType.unpack
    monkeypatch.setattr(VarType, "unpack", lambda self, *a, **k: calls.append(1) or per_value(self, *a, **k))
    count = var.max_plural() - var.max_plural() % 2
    op = P.read_plural(var, 0, count)
    answer = P.AnswerPacket(P.Division.ROBOT, 1, op.service | 0x80,
                            data=struct.pack("<I", count) + bytes(count * var.width()))
    assert op.result(answer) == [0] * count
    assert calls == []  # one unpack for the whole answer, none per value
