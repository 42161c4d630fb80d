"""The golden datagrams of vectors.json (checked against independent decoders) build and parse byte for byte."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest

from hses_tui import protocol as p
from hses_tui.protocol import VarType as V

VECTORS = json.loads((Path(__file__).with_name("vectors.json")).read_text(encoding="utf-8"))["vectors"]
BY_NAME = {v["name"]: v for v in VECTORS}
ROBOT = [v for v in VECTORS if v["port"] == "robot"]


def _pos_from(meaning: dict) -> p.Position:
    return p.Position(p.Frame(meaning["data_type"]), [a["raw"] for a in meaning["axes"]], p.Figure(meaning["figure"]),
                      meaning["tool"], meaning["user_coordinate"], meaning["extended_figure"])


def _base_from(meaning: dict) -> p.BasePosition:
    return p.BasePosition(p.Frame(meaning["data_type"]), [a["raw"] for a in meaning["axes"]])


def _text(meaning: dict, key: str = "text_bytes_hex") -> p.Text:
    return p.Text(bytes.fromhex(meaning[key]))


def _mv(m: dict):
    return m


# Each robot exchange -> the operation our builders make for it (arguments taken from the vector's meaning).
BUILD = {
    "robot.0x70.alarm_data.get_all": lambda m: p.read_alarm(m["slot"]),
    "robot.0x70.alarm_data.get_single_code": lambda m: p.read_alarm_code(m["slot"]),
    "robot.0x71.alarm_history.get_all.shift_jis_name": lambda m: p.read_alarm_history(p.AlarmCategory.MAJOR, 1),
    "robot.0x72.status.get_all": lambda m: p.read_status(),
    "robot.0x72.status.get_single_data2": lambda m: p.read_status_word(2),
    "robot.0x73.job_info.get_all": lambda m: p.read_job(0),
    "robot.0x74.axis_config.get_all": lambda m: p.read_axis_config("R1"),
    "robot.0x75.position.cartesian.get_all": lambda m: p.read_position("R1", cartesian=True),
    "robot.0x75.position.pulse.get_all": lambda m: p.read_position("R1"),
    "robot.0x76.position_error.get_all": lambda m: p.read_position_error("R1"),
    "robot.0x77.torque.get_all": lambda m: p.read_torque("R1"),
    "robot.0x78.io.read": lambda m: p.read_variable(V.IO, m["io_byte"]),
    "robot.0x78.io.write_network_input": lambda m: p.write_variable(V.IO, m["io_byte"], m["value"]),
    "robot.0x79.register.read": lambda m: p.read_variable(V.M, m["register"]),
    "robot.0x79.register.write": lambda m: p.write_variable(V.M, m["register"], m["value"]),
    "robot.0x7a.b_var.read": lambda m: p.read_variable(V.B, m["index"]),
    "robot.0x7a.b_var.write.native_1_byte": lambda m: p.write_variable(V.B, m["index"], m["value"]),
    "robot.0x7a.b_var.write.padded_4_bytes": lambda m: p.write_variable(V.B, m["index"], m["value"], slot_width=4),
    "robot.0x7b.i_var.read": lambda m: p.read_variable(V.I, m["index"]),
    "robot.0x7b.i_var.write": lambda m: p.write_variable(V.I, m["index"], m["value"]),
    "robot.0x7c.d_var.read": lambda m: p.read_variable(V.D, m["index"]),
    "robot.0x7c.d_var.write": lambda m: p.write_variable(V.D, m["index"], m["value"]),
    "robot.0x7d.r_var.read": lambda m: p.read_variable(V.R, m["index"]),
    "robot.0x7d.r_var.write": lambda m: p.write_variable(V.R, m["index"], m["value"]),
    "robot.0x7e.s_var16.read.ascii": lambda m: p.read_variable(V.S, m["index"]),
    "robot.0x7e.s_var16.read.shift_jis": lambda m: p.read_variable(V.S, m["index"]),
    "robot.0x7e.s_var16.write.ascii": lambda m: p.write_variable(V.S, m["index"], m["value"]),
    "robot.0x7f.p_var.read": lambda m: p.read_variable(V.P, m["index"]),
    "robot.0x7f.p_var.write": lambda m: p.write_variable(V.P, m["index"], _pos_from(m)),
    "robot.0x80.bp_var.read": lambda m: p.read_variable(V.BP, m["index"]),
    "robot.0x80.bp_var.write": lambda m: p.write_variable(V.BP, m["index"], _base_from(m)),
    "robot.0x81.ex_var.read": lambda m: p.read_variable(V.EX, m["index"]),
    "robot.0x81.ex_var.write": lambda m: p.write_variable(V.EX, m["index"], _base_from(m)),
    "robot.0x82.alarm_reset": lambda m: p.alarm_reset(),
    "robot.0x83.servo_on": lambda m: p.set_servo(True),
    "robot.0x84.cycle.continuous": lambda m: p.set_cycle(p.Cycle.AUTO),
    "robot.0x85.pendant_message": lambda m: p.show_message(m["message"]),
    "robot.0x86.job_start": lambda m: p.start_job(),
    "robot.0x87.job_select": lambda m: p.select_job(m["job_name"], m["line"]),
    "robot.0x88.management_time.get_all": lambda m: p.read_management_time(1),
    "robot.0x89.system_info.get_all": lambda m: p.read_system_info(11),
    "robot.0x8a.move_cartesian.straight_absolute": lambda m: p.move_cartesian(
        p.MoveKind.STRAIGHT_ABSOLUTE,
        p.CartesianTarget((m["x_um"], m["y_um"], m["z_um"]), (m["rx_0001deg"], m["ry_0001deg"], m["rz_0001deg"]),
                          p.Frame.BASE, p.Figure(m["type"]), m["extended_type"], m["tool"], m["user_coordinate"]),
        p.Speed(p.SpeedClass(m["speed_class"]), m["speed_raw"]), m["robot_group"], m["station_group"]),
    "robot.0x8b.move_pulse.link_absolute": lambda m: p.move_pulse(
        p.MoveKind.LINK_ABSOLUTE, m["robot_axes_pulse"], p.Speed(p.SpeedClass(m["speed_class"]), m["speed_raw"]),
        m["robot_group"], m["station_group"], m["tool"]),
    "robot.0x8c.s_var32.read.shift_jis_full_width": lambda m: p.read_variable(V.S, m["index"], s_width=32),
    "robot.0x8c.s_var32.write.ascii": lambda m: p.write_variable(V.S, m["index"], m["value"], s_width=32),
    "robot.0x300.io.plural_read": lambda m: p.read_plural(V.IO, m["first_index"], m["count"]),
    "robot.0x300.io.plural_write_network_input": lambda m: p.write_plural(
        V.IO, m["first_index"], [x["value"] for x in m["values"]]),
    "robot.0x301.register.plural_read": lambda m: p.read_plural(V.M, m["first_index"], m["count"]),
    "robot.0x302.b_var.plural_read": lambda m: p.read_plural(V.B, m["first_index"], m["count"]),
    "robot.0x302.b_var.plural_write": lambda m: p.write_plural(V.B, m["first_index"], [x["value"] for x in m["values"]]),
    "robot.0x303.i_var.plural_read": lambda m: p.read_plural(V.I, m["first_index"], m["count"]),
    "robot.0x304.d_var.plural_read": lambda m: p.read_plural(V.D, m["first_index"], m["count"]),
    "robot.0x304.d_var.plural_write": lambda m: p.write_plural(V.D, m["first_index"], [x["value"] for x in m["values"]]),
    "robot.0x305.r_var.plural_read": lambda m: p.read_plural(V.R, m["first_index"], m["count"]),
    "robot.0x306.s_var16.plural_read": lambda m: p.read_plural(V.S, m["first_index"], m["count"]),
    "robot.0x307.p_var.plural_read": lambda m: p.read_plural(V.P, m["first_index"], m["count"]),
    "robot.0x308.bp_var.plural_read": lambda m: p.read_plural(V.BP, m["first_index"], m["count"]),
    "robot.0x309.ex_var.plural_read": lambda m: p.read_plural(V.EX, m["first_index"], m["count"]),
    "robot.0x30a.alarm_data_sub.get_all": lambda m: p.read_alarm_detail(m["slot"]),
    "robot.0x30b.alarm_history_sub.get_all": lambda m: p.read_alarm_history_detail(p.AlarmCategory.MINOR, 1),
    "robot.0x30c.s_var32.plural_read": lambda m: p.read_plural(V.S, m["first_index"], m["count"], s_width=32),
    "robot.0x0411.encoder_temperature.read": lambda m: p.read_encoder_temperature("R1"),
    "robot.0x0411.encoder_temperature.read_single": lambda m: p.read_encoder_temperature("R1", single=True),
    "robot.0x0413.converter_temperature.read": lambda m: p.read_converter_temperature(1),
    "robot.0x0413.converter_temperature.read_single": lambda m: p.read_converter_temperature(1, single=True),
    "robot.error.status_08_command_not_defined": lambda m: p.read_variable(V.S, 0, s_width=32),
    "robot.error.status_09_invalid_element": None,  # attribute 3 does not exist: our builders refuse it
    "robot.error.status_1f_a001_instance_error": lambda m: p.read_variable(V.B, 200),
    "robot.error.status_1f_2010_manipulator_operating": lambda m: p.select_job(m["job_name"], m["line"]),
    "robot.error.status_1f_1010_command_error": lambda m: p.set_servo_raw(3),
    "robot.error.status_28_instance_not_exist": lambda m: p.read_position("R2"),
    "robot.error.status_1f_b001_undefined_position_variable": lambda m: p.read_variable(V.P, m["index"]),
}


def _request_of(exchange: str) -> dict:
    return next(v for v in ROBOT if v["exchange"] == exchange and v["direction"] == "request")


def test_every_robot_exchange_is_covered() -> None:
    assert {v["exchange"] for v in ROBOT} == set(BUILD)


@pytest.mark.parametrize("vector", [v for v in ROBOT if v["direction"] == "request"], ids=lambda v: v["name"])
def test_request_builds_byte_for_byte(vector: dict) -> None:
    build = BUILD[vector["exchange"]]
    datagram = bytes.fromhex(vector["hex"])
    packet = p.decode_request(datagram)
    assert packet.encode() == datagram
    if build is None:
        with pytest.raises(p.InvalidRequest):
            p.read_status_word(3)
        return
    op = build(vector["meaning"])
    assert op.request(vector["fields"]["request_id"]).encode() == datagram


def _decoded(vector: dict):
    request = _request_of(vector["exchange"])
    build = BUILD[vector["exchange"]]
    answer = p.decode_answer(bytes.fromhex(vector["hex"]))
    assert answer.encode() == bytes.fromhex(vector["hex"])
    assert answer.request_id == request["fields"]["request_id"]
    if build is None:
        op = p.Operation(0x72, 1, 3, p.Service.GET_SINGLE, b"", p.Kind.READ, "read status element 3", bytes)
    else:
        op = build(request["meaning"])
    return op, answer


@pytest.mark.parametrize("vector", [v for v in ROBOT if v["direction"] == "answer" and "error" in v["meaning"]],
                         ids=lambda v: v["name"])
def test_error_answer_becomes_controller_error(vector: dict) -> None:
    op, answer = _decoded(vector)
    with pytest.raises(p.ControllerError) as caught:
        op.result(answer)
    error = caught.value
    meaning = vector["meaning"]
    assert error.status == meaning["status"]
    assert error.code == meaning.get("added_status", 0)
    assert error.meaning and "unknown" not in error.meaning
    assert op.label in str(error)


def _check_position(value, m: dict) -> None:
    assert int(value.frame) == m["data_type"]
    assert int(value.figure) == m["figure"]
    assert value.figure.bits() == m["figure_bits"]
    assert (value.tool, value.user_frame, value.extended_figure) == (m["tool"], m["user_coordinate"],
                                                                     m["extended_figure"])
    assert list(value.axes) == [a["raw"] for a in m["axes"]]
    for axis, shown in zip(m["axes"], value.values()):
        if "value" in axis:
            assert shown == pytest.approx(axis["value"])


def _check_base(value, m: dict) -> None:
    assert int(value.frame) == m["data_type"]
    assert list(value.axes) == [a["raw"] for a in m["axes"]]


def _check_text(value: p.Text, m: dict) -> None:
    assert value.raw == bytes.fromhex(m["text_bytes_hex"])
    assert value.text == m["text"]


def _check_alarm(value: p.Alarm, m: dict) -> None:
    assert (value.code, value.data, value.type) == (m["code"], m["data"], m["type"])
    assert value.time.text == m["time"]
    assert value.name.raw == bytes.fromhex(m["name_bytes_hex"])
    assert value.name.text == m["name"]
    if "sub_code_info" in m:
        assert value.sub_code_info.text == m["sub_code_info"]
        assert value.sub_code_data.text == m["sub_code_data"]
        assert value.sub_code_reverse.text == m["sub_code_reverse"]


def _check(value, m: dict, exchange: str) -> None:
    command = exchange.split(".")[1]
    if "summary" in m and value is None or m.get("summary", "").startswith(("write accepted", "accepted", "move")):
        assert value is None
    elif command in ("0x70", "0x71", "0x30a", "0x30b"):
        if "element" in _request_of(exchange)["meaning"]:
            assert value == m["code"]
        else:
            _check_alarm(value, m)
    elif command == "0x72":
        if "data1" in m:
            assert (value.data1, value.data2) == (m["data1"], m["data2"])
            bits = value.bits()
            expected = dict(m["data1_bits"], **m["data2_bits"])
            expected["speed_limited"] = expected.pop("safety_speed_limited")
            assert bits == expected
        else:
            assert value == m["data2"]
            assert p.Status(0, value).bits() | m["data2_bits"] == p.Status(0, value).bits()
    elif command == "0x73":
        assert value.name.text == m["job_name"]
        assert (value.line, value.step, value.speed_override_raw) == (m["line"], m["step"], m["speed_override_raw"])
        assert value.speed_override_percent == m["speed_override_percent"]
    elif command == "0x74":
        assert list(value.names) == m["axis_names"]
        assert list(value.present) == m["present_axes"]
    elif command in ("0x75", "0x7f"):
        _check_position(value, m)
    elif command in ("0x80", "0x81"):
        _check_base(value, m)
    elif command in ("0x76", "0x77", "0x0411"):
        assert list(value.values[:len(m["axes"])]) == [a["value"] for a in m["axes"]]
    elif command == "0x0413":
        assert value.celsius == m["converter_temperature"]
        assert list(value.reserved) == m["reserved"]
    elif command == "0x78":
        assert value == m["value"]
        on = [s.lstrip("#") for s, bit in zip(p.io_signals(1), m["bits_lsb_first"]) if bit]
        assert on == m["signals_on"]
    elif command in ("0x79", "0x7a", "0x7b", "0x7c", "0x7d"):
        assert value == pytest.approx(m["value"])
    elif command in ("0x7e", "0x8c"):
        _check_text(value, m)
    elif command == "0x88":
        assert value.start.text == m["start_time"] and value.elapsed.text == m["elapsed_time"]
        assert value.elapsed_seconds == m["elapsed_hours"] * 3600 + m["elapsed_minutes"] * 60 + m["elapsed_seconds"]
    elif command == "0x89":
        assert (value.software_version.text, value.model.text, value.parameter_version.text) == (
            m["software_version"], m["model"], m["parameter_version"])
    elif command.startswith("0x30"):
        if "values" not in m:
            assert value == m["count"]
            return
        for got, want in zip(value, m["values"], strict=True):
            if "data_type" in want and "figure" in want:
                _check_position(got, want)
            elif "data_type" in want:
                _check_base(got, want)
            elif "text" in want:
                _check_text(got, want)
            else:
                assert got == pytest.approx(want["value"])
    else:  # pragma: no cover - a new vector without a check
        raise AssertionError(f"no check for {exchange}")


@pytest.mark.parametrize("vector", [v for v in ROBOT if v["direction"] == "answer" and "error" not in v["meaning"]],
                         ids=lambda v: v["name"])
def test_answer_parses_to_its_meaning(vector: dict) -> None:
    op, answer = _decoded(vector)
    value = op.result(answer)
    _check(value, vector["meaning"], vector["exchange"])
    # What the simulator sends for this value is the vector's data part, byte for byte.
    if hasattr(value, "encode"):
        assert value.encode() == answer.data


# --------------------------------------------------------------------------- file control

FILES = [v for v in VECTORS if v["port"] == "file"]


@pytest.mark.parametrize("vector", FILES, ids=lambda v: v["name"])
def test_file_datagrams_round_trip(vector: dict) -> None:
    datagram = bytes.fromhex(vector["hex"])
    packet = p.decode_request(datagram) if vector["direction"] == "request" else p.decode_answer(datagram)
    assert packet.encode() == datagram
    assert packet.division == p.Division.FILE


def _flow(exchange: str) -> list[dict]:
    return [v for v in FILES if v["exchange"] == exchange]


@pytest.mark.parametrize("exchange", ["file.list.jbi.small_example", "file.list.jbi.full_blocks"])
def test_file_list_flow(exchange: str) -> None:
    flow = _flow(exchange)
    rid = flow[0]["fields"]["request_id"]
    assert p.file_request(p.Service.FILE_LIST, rid, p.encode_name("*.JBI", pattern=True)) == bytes.fromhex(flow[0]["hex"])
    data = b""
    for packet in flow[1:]:
        if packet["direction"] == "answer":
            answer = p.decode_answer(bytes.fromhex(packet["hex"]))
            data += answer.data
            assert p.controller_data(p.Service.FILE_LIST, rid, answer.block, answer.data) == bytes.fromhex(packet["hex"])
        else:
            assert p.file_ack(p.Service.FILE_LIST, rid, packet["meaning"]["acks_block"]) == bytes.fromhex(packet["hex"])
    names = p.parse_file_list(data)
    assert names == flow[-2]["meaning"]["file_names_after_reassembly"]
    assert p.build_file_list([n.encode() for n in names]) == data
    assert [b for b, _ in p.split_blocks(data, len(p.decode_answer(bytes.fromhex(flow[1]["hex"])).data))] == [
        p.decode_answer(bytes.fromhex(x["hex"])).block for x in flow if x["direction"] == "answer"]


def test_file_save_flow() -> None:
    flow = _flow("file.save.test_jbi")
    rid = flow[0]["fields"]["request_id"]
    assert p.file_request(p.Service.FILE_SAVE, rid, p.encode_name("TEST.JBI")) == bytes.fromhex(flow[0]["hex"])
    data = b"".join(p.decode_answer(bytes.fromhex(v["hex"])).data for v in flow if v["direction"] == "answer")
    last = flow[-2]["meaning"]
    assert len(data) == last["file_size"]
    assert hashlib.sha256(data).hexdigest() == last["file_sha256"]
    blocks = p.split_blocks(data)
    sent = [v for v in flow if v["direction"] == "answer"]
    assert [p.controller_data(p.Service.FILE_SAVE, rid, b, c) for b, c in blocks] == [bytes.fromhex(v["hex"]) for v in sent]
    acks = [v for v in flow[1:] if v["direction"] == "request"]
    assert [p.file_ack(p.Service.FILE_SAVE, rid, b) for b, _ in blocks] == [bytes.fromhex(v["hex"]) for v in acks]


def test_file_load_flow() -> None:
    flow = _flow("file.load.newjob_jbi")
    rid = flow[0]["fields"]["request_id"]
    assert p.file_request(p.Service.FILE_LOAD, rid, p.encode_name("NEWJOB.JBI")) == bytes.fromhex(flow[0]["hex"])
    assert p.controller_ack(p.Service.FILE_LOAD, rid, 0) == bytes.fromhex(flow[1]["hex"])
    client_blocks = [v for v in flow[2:] if v["direction"] == "request"]
    data = b"".join(p.decode_request(bytes.fromhex(v["hex"])).data for v in client_blocks)
    assert hashlib.sha256(data).hexdigest() == client_blocks[-1]["meaning"]["file_sha256"]
    blocks = p.split_blocks(data)
    assert [p.file_data(p.Service.FILE_LOAD, rid, b & 0x7FFFFFFF, c, bool(b & p.LAST_BLOCK)) for b, c in blocks] == [
        bytes.fromhex(v["hex"]) for v in client_blocks]
    acks = [v for v in flow[2:] if v["direction"] == "answer"]
    assert [p.controller_ack(p.Service.FILE_LOAD, rid, b) for b, _ in blocks] == [bytes.fromhex(v["hex"]) for v in acks]


def test_file_delete_and_missing_file() -> None:
    delete = _flow("file.delete.oldjob_jbi")
    rid = delete[0]["fields"]["request_id"]
    assert p.file_request(p.Service.FILE_DELETE, rid, p.encode_name("OLDJOB.JBI")) == bytes.fromhex(delete[0]["hex"])
    assert p.controller_ack(p.Service.FILE_DELETE, rid, p.LAST_BLOCK) == bytes.fromhex(delete[1]["hex"])
    missing = _flow("file.error.save_missing_file_e2b3")
    rid = missing[0]["fields"]["request_id"]
    assert p.controller_error(p.Service.FILE_SAVE, rid, 0xE2B3) == bytes.fromhex(missing[1]["hex"])
    answer = p.decode_answer(bytes.fromhex(missing[1]["hex"]))
    error = p.ControllerError(answer.status, answer.added_status, "download NOFILE.JBI")
    assert "file not found" in error.meaning and error.hint
