"""Codec units: validation before sending, typed errors, round trips and a fuzzed decoder."""

from __future__ import annotations

import re
import struct

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hses_tui import protocol as p
from hses_tui.protocol import VarType as V
from hses_tui.protocol import codes

# --------------------------------------------------------------------------- codes and errors

PROTOCOL_CODES = {0x1010, 0x1020, 0x2010, 0x2100, 0x3010, 0x3450, 0x4040, 0x5110, 0x6120, 0xA000, 0xA001, 0xA002,
                  0xA100, 0xB001, 0xB00E, 0xC001, 0xCFFF, 0xD8F1, 0xD8FA, 0xE24F, 0xE289, 0xE28A, 0xE2B2, 0xE2B3,
                  0xE444, 0xE4A1, 0xE4A9, 0xFFF0, 0xFFF6, 0xFFFE}


def test_every_code_of_the_protocol_has_a_sentence() -> None:
    assert len(codes.ADDED_STATUS_TEXT) >= 140
    assert PROTOCOL_CODES <= set(codes.ADDED_STATUS_TEXT)
    for code, text in codes.ADDED_STATUS_TEXT.items():
        assert text and text[0].islower() or text[0].isupper(), hex(code)


def test_controller_error_reads_as_a_sentence_with_a_hint() -> None:
    error = p.ControllerError(0x1F, (0x2100,), "write B005")
    assert error.code == 0x2100
    assert "command remote not set" in str(error)
    assert "REMOTE" in error.hint
    assert str(error).startswith("write B005: refused by the controller")
    bare = p.ControllerError(0x08, (), "read S000")
    assert bare.code == 0 and "not defined" in bare.meaning and bare.hint == ""
    unknown = p.ControllerError(0x1F, (0x7777,))
    assert "0x7777" in unknown.meaning


# --------------------------------------------------------------------------- framing

def _status_answer(**changes) -> bytes:
    return p.AnswerPacket(p.Division.ROBOT, 1, 0x81, data=b"\x44\0\0\0\x40\0\0\0", **changes).encode()


@pytest.mark.parametrize("mutate, code", [
    (lambda d: d[:31], None),
    (lambda d: b"XERC" + d[4:], 0xE4A6),
    (lambda d: d[:4] + b"\x21\x00" + d[6:], 0xE4A5),
    (lambda d: d[:6] + b"\x09\x00" + d[8:], 0xE4A7),
    (lambda d: d[:6] + struct.pack("<H", 480) + d[8:] + bytes(472), 0xE49E),
    (lambda d: d[:9] + b"\x07" + d[10:], 0xE4A3),
    (lambda d: d[:-1], 0xE4A7),
])
def test_malformed_datagrams_raise_protocol_error_with_the_controllers_code(mutate, code) -> None:
    with pytest.raises(p.ProtocolError) as caught:
        p.decode_answer(mutate(_status_answer()))
    assert caught.value.code == code


def test_answer_to_another_request_is_refused() -> None:
    answer = p.decode_answer(_status_answer())
    with pytest.raises(p.ProtocolError):
        p.read_job().result(answer)  # 0x81 is right, but the data is 8 bytes, not 44
    wrong_service = p.AnswerPacket(p.Division.ROBOT, 1, 0x8E, data=bytes(8))
    with pytest.raises(p.ProtocolError, match="does not match"):
        p.read_status().result(wrong_service)


def test_packets_refuse_oversized_data() -> None:
    with pytest.raises(ValueError):
        p.RequestPacket(1, 1, 0x72, 1, 0, 1, bytes(480))
    with pytest.raises(ValueError):
        p.RequestPacket(1, 256, 0x72, 1, 0, 1)


# --------------------------------------------------------------------------- validation before sending

@pytest.mark.parametrize("var, value", [
    (V.B, 256), (V.B, -1), (V.B, 1.5), (V.B, True), (V.I, 32768), (V.I, -32769), (V.D, 2**31), (V.M, 65536),
    (V.R, float("nan")), (V.R, float("inf")), (V.R, 1e39), (V.R, "1.0"), (V.IO, 300),
    (V.S, "X" * 17), (V.S, "日本語の長い文字列です"), (V.S, "€uro sign"), (V.S, "a\x00b"), (V.P, 5), (V.BP, "x"),
])
def test_invalid_values_are_refused_before_anything_is_built(var, value) -> None:
    with pytest.raises(p.InvalidRequest):
        p.write_variable(var, 1, value)


def test_strings_fit_by_bytes_not_characters() -> None:
    p.write_variable(V.S, 0, "溶接テスト12345")  # 10 + 5 = 15 bytes in Shift-JIS
    with pytest.raises(p.InvalidRequest, match="bytes"):
        p.write_variable(V.S, 0, "溶接テスト溶接テス")  # 9 full-width characters = 18 bytes
    p.write_variable(V.S, 0, "溶接テスト溶接テス", s_width=32)


def test_index_limits_and_read_only_registers() -> None:
    with pytest.raises(p.InvalidRequest, match="B100"):
        p.read_variable(V.B, 100, limit=100)
    with pytest.raises(p.InvalidRequest, match="M559"):
        p.write_variable(V.M, 560, 1)
    p.read_variable(V.M, 999)
    with pytest.raises(p.InvalidRequest, match="even"):
        p.read_plural(V.B, 0, 3)
    with pytest.raises(p.InvalidRequest, match="fit"):
        p.read_plural(V.D, 0, 119)


def test_job_select_refuses_extension_and_bad_names() -> None:
    for bad in ("MAIN.JBI", "", "A/B", "X" * 33):
        with pytest.raises(p.InvalidRequest):
            p.select_job(bad)


def test_control_groups_and_addresses() -> None:
    assert p.ControlGroup.parse("r2").pulse_instance == 2
    assert p.ControlGroup.parse("B1").cartesian_instance == 111
    assert p.ControlGroup.of_instance(23) == (p.ControlGroup("S", 3), False)
    for bad in ("R9", "S25", "X1", ""):
        with pytest.raises(p.InvalidRequest):
            p.ControlGroup.parse(bad)
    assert str(p.parse_address("bp7")) == "BP007"
    assert str(p.parse_address("IO1001")) == "IO1001"
    assert p.parse_range("B010-B019") == (V.B, 10, 10)
    assert p.parse_range("D5") == (V.D, 5, 1)
    for bad in ("B010-D019", "B019-B010", "Q1", "B-1"):
        with pytest.raises(p.InvalidRequest):
            p.parse_range(bad)
    assert p.io_signals(2701)[0] == "#27010"
    assert p.io_area_of(2701).writable and not p.io_area_of(1001).writable
    assert p.io_area_of(2501, "dx100").name == "network input"


def test_operator_input_parsing() -> None:
    assert V.B.parse_value("0x1F") == 31
    assert V.R.parse_value("1.5") == 1.5
    assert V.S.parse_value("OK").raw == b"OK"
    for var, text in ((V.B, "300"), (V.I, "abc"), (V.R, "nan"), (V.D, "1.5")):
        with pytest.raises(p.InvalidRequest):
            var.parse_value(text)
    assert V.R.normalize(1.1) == struct.unpack("<f", struct.pack("<f", 1.1))[0]


@pytest.mark.parametrize("var, start, count, limit, expected", [
    (V.B, 0, 100, 100, [(0, 100)]),
    (V.B, 0, 1000, 1000, [(0, 474), (474, 474), (948, 52)]),
    (V.B, 10, 3, 100, [(10, 4)]),
    (V.B, 97, 3, 100, [(96, 4)]),
    (V.D, 0, 1000, 1000, [(i, 118) for i in range(0, 944, 118)] + [(944, 56)]),
    (V.P, 0, 128, 128, [(i, 9) for i in range(0, 126, 9)] + [(126, 2)]),
    (V.B, 5, 1, 100, [(5, 1)]),
])
def test_plural_plans_use_the_fewest_datagrams(var, start, count, limit, expected) -> None:
    plan = p.plan_plural_reads(var, start, count, limit)
    assert plan == expected
    covered = {i for first, n in plan for i in range(first, first + n)}
    assert set(range(start, start + count)) <= covered
    for first, n in plan:
        if n > 1:
            p.read_plural(var, first, n, limit=limit)  # every planned read is a valid datagram


# --------------------------------------------------------------------------- file names

@pytest.mark.parametrize("name", ["../x", "/etc/passwd", "A\x00B.JBI", "A\x1bB.JBI", "X" * 300, "..", "C:X.JBI",
                                  "a\\b", "", " LEAD.JBI", "BAD\ufffd.JBI", "*.JBI"])
def test_hostile_file_names_are_refused(name: str) -> None:
    with pytest.raises(p.InvalidRequest):
        p.check_file_name(name)


def test_plain_names_pass() -> None:
    for name in ("MASTER.JBI", "WELD-A01.JBI", "溶接.JBI", "[bold].JBI", "ALL.PRM"):
        assert p.check_file_name(name) == name


# --------------------------------------------------------------------------- round trips

ints32 = st.integers(-2**31, 2**31 - 1)


@given(st.sampled_from(list(p.Frame)), st.lists(ints32, min_size=8, max_size=8), st.integers(0, 255),
       st.integers(0, 63), st.integers(0, 63), st.integers(0, 31))
def test_position_round_trip(frame, axes, figure, tool, user, ext) -> None:
    pos = p.Position(frame, axes, p.Figure(figure), tool, user, ext)
    assert p.Position.decode(pos.encode()) == pos
    assert p.VarType.P.unpack(p.VarType.P.pack(pos)) == pos


@given(st.integers(0, 0xFF), st.integers(0, 0x7F))
def test_status_round_trip(d1, d2) -> None:
    status = p.Status(d1, d2 & ~1)
    again = p.Status.from_flags(**status.bits())
    assert again == status
    assert p.Status.decode(status.encode()) == status


@given(st.binary(max_size=16).filter(lambda b: b"\x00" not in b), st.binary(max_size=32).filter(lambda b: b"\x00" not in b),
       st.integers(0, 9999), st.integers(0, 2**32 - 1), st.integers(0, 27))
def test_alarm_round_trip_keeps_raw_bytes(time, name, code, data, kind) -> None:
    alarm = p.Alarm(code, data, kind, p.Text(time), p.Text(name))
    again = p.Alarm.decode(alarm.encode())
    assert again.name.raw == name and again.time.raw == time and again.code == code
    assert isinstance(again.name.text, str)  # invalid Shift-JIS decodes with replacement marks, never raises


@given(st.sampled_from([V.B, V.I, V.D, V.M, V.IO]), st.data())
def test_integer_variables_round_trip(var, data) -> None:
    low, high = {V.B: (0, 255), V.IO: (0, 255), V.I: (-32768, 32767), V.D: (-2**31, 2**31 - 1), V.M: (0, 65535)}[var]
    value = data.draw(st.integers(low, high))
    assert var.unpack(var.pack(value)) == value


@given(st.floats(width=32, allow_nan=False, allow_infinity=False))
def test_real_round_trip(value) -> None:
    assert V.R.unpack(V.R.pack(value)) == value


@given(st.text(alphabet=st.characters(codec="cp932", exclude_characters="\x00¢£¬‖−〜"), max_size=16))
def test_string_round_trip_or_refusal(text) -> None:
    try:
        packed = V.S.pack(text)
    except p.InvalidRequest:
        assert len(text.encode("cp932")) > 16
        return
    assert V.S.unpack(packed).text == text.encode("cp932").decode("cp932")


# --------------------------------------------------------------------------- fuzz: only typed errors come out

ALL_READS = [p.read_status(), p.read_alarm(1), p.read_alarm_detail(1), p.read_job(), p.read_axis_config(),
             p.read_position(), p.read_position_error(), p.read_torque(), p.read_management_time(1),
             p.read_system_info(), p.read_regen_power(), p.read_converter_temperature(), p.read_encoder_temperature(),
             p.read_plural(V.P, 0, 2), p.read_plural(V.S, 0, 3), p.read_plural(V.B, 0, 4), p.read_variable(V.R, 0),
             p.read_variable(V.EX, 0), p.write_plural(V.B, 0, [1, 2]), p.alarm_reset()]


@settings(max_examples=400)
@given(st.binary(max_size=600))
def test_decoders_raise_only_protocol_error_on_random_bytes(blob) -> None:
    for decode in (p.decode_answer, p.decode_request):
        try:
            decode(blob)
        except p.ProtocolError:
            pass


@settings(max_examples=300)
@given(st.binary(min_size=32, max_size=511), st.sampled_from(ALL_READS))
def test_answers_with_random_bodies_give_typed_errors(blob, op) -> None:
    header = p.AnswerPacket(p.Division.ROBOT, 1, op.service | 0x80).encode()[:32]
    body = blob[32:]
    datagram = header[:6] + struct.pack("<H", len(body)) + header[8:25] + blob[25:26] + b"\x00\x00" + header[28:] + body
    try:
        answer = p.decode_answer(datagram)
        op.result(answer)
    except (p.ProtocolError, p.ControllerError):
        pass


def test_labels_name_the_target() -> None:
    assert p.write_variable(V.B, 5, 3).label == "write B005"
    assert p.read_plural(V.D, 0, 10).label == "read D000-D009"
    assert re.search("servo ON", p.set_servo(True).label)
    assert p.set_servo(True).kind is p.Kind.CONTROL and p.write_variable(V.B, 5, 3).kind is p.Kind.WRITE
    assert p.read_status().retryable and not p.alarm_reset().retryable


@given(st.integers(0, 255), st.sampled_from([
    p.read_status(), p.read_job(), p.read_position("R1", True), p.read_alarm(1),
    p.read_variable(V.D, 7), p.write_variable(V.B, 3, 200), p.read_plural(V.B, 0, 474)]))
def test_a_datagram_from_the_template_is_the_packet_built_anew(request_id, op) -> None:
    assert op.datagram(request_id) == op.request(request_id).encode()
    assert op.datagram(request_id) == op.request(request_id).encode()  # the cached path too


def test_a_bad_request_id_is_refused_by_the_template_path_as_by_the_packet() -> None:
    op = p.read_status()
    for bad in (-1, 256, 1.0):
        with pytest.raises((ValueError, TypeError)):
            op.datagram(bad)


@given(st.integers(0, 255), st.integers(0, 0x7FFF_FFFF), st.binary(max_size=479), st.booleans())
def test_upload_blocks_packed_directly_match_the_request_layout(request_id, block, chunk, last) -> None:
    built = p.RequestPacket(p.Division.FILE, request_id, 0, 0, 0, p.Service.FILE_LOAD, chunk, ack=1,
                            block=block | p.LAST_BLOCK if last else block).encode()
    assert p.file_data(p.Service.FILE_LOAD, request_id, block, chunk, last) == built


def test_the_lazy_exports_are_the_modules_own_objects() -> None:
    # protocol/__init__.py and protocol/values.py load a module when one of its names is first
    # used (issue 14, start-up): every exported name is there, and is the defining module's object.
    import importlib

    import hses_tui.protocol as P
    from hses_tui.protocol import values

    for name in P.__all__:
        obj = getattr(P, name)
        home = getattr(obj, "__module__", None)
        if home is not None and not hasattr(obj, "__file__"):
            assert getattr(importlib.import_module(home), name) is obj, name
    for name in values.__all__:
        assert getattr(values, name) is getattr(P, name)
    namespace: dict = {}
    exec("from hses_tui.protocol import *", namespace)
    assert {n for n in namespace if not n.startswith("__")} == set(P.__all__)
    with pytest.raises(AttributeError):
        P.no_such_name  # noqa: B018
