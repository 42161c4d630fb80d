"""hses_tui.context's parsers and lookups (FILES.md): numbering, tolerance, never an exception.

The property tests feed random bytes, random text and random mixes of real section lines: a parser
may skip and warn, never raise, and what it returns is always well formed.
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hses_tui.context import (REMEDIES, AmbiguousName, Names, Signal, parse_ioname, parse_job,
                              parse_signal, parse_varname, remedy_for)
from hses_tui.context.alarms import history_csv, merge_history
from hses_tui.protocol import Address, Alarm, AlarmCategory, InvalidRequest, Text, VarType


def B(n: int) -> Address:
    return Address(VarType.B, n)


# ------------------------------------------------------------------------------- IONAME.DAT
def test_ioname_numbering_follows_files_md() -> None:
    lines = ["/IONAME", "//IN", "A,B,,D", ",,,", "NINTH", "//OUT", "CLAMP", "//EXIN", "EXT", "//EXOUT",
             ",LAMP"]
    parsed = parse_ioname(("\r\n".join(lines) + "\r\n").encode("ascii"))
    assert parsed.warnings == []
    assert parsed.signals == {Signal(10): "A", Signal(11): "B", Signal(13): "D",
                              Signal(20): "NINTH",  # index 8: group 2, bit 0 (FILES.md)
                              Signal(10010): "CLAMP", Signal(20010): "EXT", Signal(30011): "LAMP"}
    assert Signal(20010).byte == 2001 and Signal(20017).bit == 7


def test_ioname_decodes_shift_jis_and_keeps_comments() -> None:
    data = "//IN\r\nワーク検出,ｸﾗﾝﾌﾟ開,'SPARE\r\n".encode("cp932")
    parsed = parse_ioname(data)
    assert parsed.signals == {Signal(10): "ワーク検出", Signal(11): "ｸﾗﾝﾌﾟ開", Signal(12): "'SPARE"}


def test_ioname_skips_what_it_does_not_know_and_says_so() -> None:
    data = b"NOISE,BEFORE\r\n//CRC 1234\r\nX,Y\r\n//IN\r\nA,B,C,D,E,F\r\nG\r\n\x81\x20\r\n"
    parsed = parse_ioname(data)
    assert parsed.signals[Signal(10)] == "A" and parsed.signals[Signal(13)] == "D"
    assert parsed.signals[Signal(14)] == "G"  # E and F (fields 5, 6) skipped, not shifted onward
    assert "E" not in parsed.signals.values() and "F" not in parsed.signals.values()
    assert any("at most 4" in w for w in parsed.warnings)
    assert any("not valid cp932" in w for w in parsed.warnings)
    assert "NOISE" not in parsed.signals.values() and "X" not in parsed.signals.values()


def test_ioname_second_line_starts_at_the_fifth_signal() -> None:
    parsed = parse_ioname(b"//IN\r\nA,B,C,D,E\r\nG\r\n")
    assert parsed.signals[Signal(14)] == "G"  # line 2, field 0: index 4, #00014


# ------------------------------------------------------------------------------ VARNAME.DAT
def test_varname_sections_and_entries() -> None:
    text = ("/VARNAME\r\n///B\r\n0  0,0,CYCLE_MODE\r\n10  3,7,PART_COUNT\r\n11  0,0,\r\n"
            "///D\r\n0 0,0,PARTS_MADE\r\n///BP\r\n0  0,0,TRACK_HOME\r\n///EX\r\n1  0,0,POS_1\r\n"
            "///S\r\n1  0,0,品番\r\n")
    parsed = parse_varname(text.encode("cp932"))
    assert parsed.warnings == []
    assert parsed.variables == {B(0): "CYCLE_MODE", B(10): "PART_COUNT",
                                Address(VarType.D, 0): "PARTS_MADE",
                                Address(VarType.BP, 0): "TRACK_HOME",
                                Address(VarType.EX, 1): "POS_1", Address(VarType.S, 1): "品番"}
    assert [e.fields for e in parsed.entries if e.address == B(10)] == [(3, 7)]  # kept, meaning [?]


def test_varname_section_ends_at_the_first_line_that_does_not_match() -> None:
    parsed = parse_varname(b"///B\r\n0  0,0,KEPT\r\nsomething else\r\n1  0,0,SKIPPED\r\n///I\r\n"
                           b"2  0,0,AGAIN\r\n///Q\r\n3  0,0,UNKNOWN\r\n")
    assert parsed.variables == {B(0): "KEPT", Address(VarType.I, 2): "AGAIN"}
    assert len(parsed.warnings) == 1 and "line 3" in parsed.warnings[0]


# ------------------------------------------------------------------------------------ Names
def test_names_lookup_both_ways_case_insensitive() -> None:
    names = Names(variables={B(10): "PART_COUNT", Address(VarType.S, 1): "品番"},
                  signals={Signal(20010): "EXT START", Signal(10011): "Torch Clean"})
    assert names.lookup("part_count") == B(10) and names.lookup("  Part_Count ") == B(10)
    assert names.lookup("ext start") == Signal(20010) and names.lookup("TORCH CLEAN") == Signal(10011)
    assert names.lookup("品番") == Address(VarType.S, 1) and names.lookup("nothing") is None
    assert names.label(B(10)) == "B010 PART_COUNT" and names.label(B(11)) == "B011"
    assert names.byte_names(2001) == ("EXT START",) + (None,) * 7
    assert [str(t) for t, _ in names.search("t")] == ["B010", "#10011", "#20010"]


def test_a_shared_name_is_ambiguous_not_a_guess() -> None:
    names = Names(variables={B(1): "SAME", B(2): "same"})
    assert names.find("Same") == [B(1), B(2)]
    with pytest.raises(AmbiguousName, match="B001, B002"):
        names.lookup("SAME")


def test_signal_syntax() -> None:
    assert parse_signal("#20010") == Signal(20010) and str(Signal(10)) == "#00010"
    for bad in ("#20018", "#9", "20010", "#", "#123456"):
        with pytest.raises(InvalidRequest):
            parse_signal(bad)


# -------------------------------------------------------------------------------------- JBI
JOB = ("/JOB\r\n//NAME MASTER\r\n//POS\r\n///NPOS 1,0,0,0,0,0\r\n///TOOL 0\r\n///POSTYPE PULSE\r\n"
       "///PULSE\r\nC00000=1,2,3,4,5,6\r\n//INST\r\n///DATE 2024/05/14 08:30\r\n///ATTR SC,RW\r\n"
       "///GROUP1 RB1\r\nNOP\r\nCALL JOB:HOME\r\nMOVJ C00000 VJ=10.00\r\n'a comment\r\n"
       "CALL JOB:WELD-A01 IF IN#(1)=ON\r\nCALL JOB:HOME\r\nEND\r\n")


def test_job_lines_are_numbered_from_nop() -> None:
    job = parse_job(JOB.encode("ascii"))
    assert job.warnings == [] and job.name == "MASTER" and job.date == "2024/05/14 08:30"
    assert job.line(0).text == "NOP" and job.line(2).text == "MOVJ C00000 VJ=10.00"
    assert job.line(6).text == "END" and job.line(7) is None and job.line(-1) is None
    assert job.calls == ["HOME", "WELD-A01"]
    assert [ln.number for ln in job.around(1, before=2, after=1)] == [0, 1, 2]
    assert [ln.number for ln in job.around(99, before=1, after=1)] == [5, 6]


def test_a_damaged_job_gives_what_it_can_and_warnings() -> None:
    job = parse_job(b"/JOB\r\n//NAME CUT\r\n//INST\r\nNOP\r\nMOVJ C00000")
    assert [ln.text for ln in job.lines] == ["NOP", "MOVJ C00000"]
    assert any("no END" in w for w in job.warnings)
    assert parse_job(b"\x00\xff garbage").warnings


# --------------------------------------------------------------------------- alarms, remedies
def _alarm(code: int, when: str, name: str = "X") -> Alarm:
    return Alarm(code, 1, 1, Text(when.encode()), Text(name.encode()))


def test_history_merges_newest_first_across_classes() -> None:
    merged = merge_history({
        AlarmCategory.MAJOR: [_alarm(1, "2024/05/13 10:00"), _alarm(2, "2024/05/01 09:00")],
        AlarmCategory.USER: [_alarm(3, "2024/05/13 11:00"), _alarm(4, "bad time")],
        AlarmCategory.OFFLINE: [_alarm(5, "2024/05/02 00:00")]})
    assert [e.alarm.code for e in merged] == [3, 1, 5, 2, 4]
    assert [e.category_name for e in merged][:2] == ["user (user)", "major"]
    csv = history_csv(merged).splitlines()
    assert csv[0] == "time,code,sub_code,name,category" and csv[1] == "2024/05/13 11:00,3,1,X,user (user)"


def test_csv_never_carries_a_formula() -> None:
    row = history_csv(merge_history({AlarmCategory.MINOR: [_alarm(9, "2024/05/13 10:00",
                                                                   "=HYPERLINK(1)")]}))
    assert ",'=HYPERLINK(1)," in row


def test_remedies_say_where_they_come_from() -> None:
    assert all(r.source and r.check for r in REMEDIES.values())
    assert "encoder" in remedy_for(1377).check.lower()
    assert remedy_for(8100, AlarmCategory.USER).source.startswith("PROTOCOL.md")
    assert remedy_for(8100, AlarmCategory.MAJOR) is None and remedy_for(1) is None


# ----------------------------------------------------------------------- property tests
SECTION_LINES = st.sampled_from(["//IN", "//OUT", "//EXIN", "//EXOUT", "///B", "///I", "///D", "///R",
                                 "///S", "///P", "///BP", "///EX", "/", "//", "///", "//NAME X", "//INST",
                                 "NOP", "END", "CALL JOB:", "CALL JOB:X", "1  0,0,NAME", "99999 1,2,",
                                 "0  0,0", ",,,", "A,B,C,D,E", "'C", "9" * 40 + " 1,1,Y"])
LINES = st.lists(st.one_of(SECTION_LINES, st.text(max_size=40)), max_size=60)
FAST = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _well_formed(io, var, job) -> None:
    assert all(isinstance(s, Signal) and isinstance(n, str) and n for s, n in io.signals.items())
    assert all(isinstance(w, str) for w in io.warnings + var.warnings + job.warnings)
    assert all(isinstance(a, Address) for a in var.variables)
    assert [ln.number for ln in job.lines] == list(range(len(job.lines)))
    names = Names.combine([Names(signals=io.signals), Names(variables=var.variables)])
    for target, name in names.items():
        assert target in names.find(name)


@FAST
@given(st.binary(max_size=2000), st.sampled_from(["cp932", "ascii", "utf-8", "latin-1"]))
def test_random_bytes_never_raise(data: bytes, encoding: str) -> None:
    _well_formed(parse_ioname(data, encoding), parse_varname(data, encoding), parse_job(data, encoding))


@FAST
@given(LINES, st.sampled_from(["\r\n", "\n", "\r"]))
def test_random_section_mixes_never_raise(lines: list[str], newline: str) -> None:
    text = newline.join(lines)
    _well_formed(parse_ioname(text), parse_varname(text), parse_job(text))
    raw = text.encode("cp932", errors="replace")
    _well_formed(parse_ioname(raw), parse_varname(raw), parse_job(raw))
