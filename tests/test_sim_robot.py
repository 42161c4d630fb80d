"""Robot port of the simulator: the §11.1 validation order, every read command, variables, plural rules."""

from __future__ import annotations

import struct

import pytest

from hses_tui.protocol import (AlarmCategory, ControllerError, RequestPacket, VarType, decode_answer, read_alarm,
                               read_alarm_detail, read_alarm_history, read_alarm_history_detail, read_axis_config,
                               read_converter_temperature, read_encoder_temperature, read_job,
                               read_management_time, read_plural, read_position, read_position_error,
                               read_regen_power, read_status, read_status_word, read_system_info, read_torque,
                               read_variable, write_plural, write_variable)
from hses_tui.protocol.operation import Operation
from hses_tui.sim import MODELS, SimConfig, Simulator

ADDR = ("127.0.0.1", 50000)


def run(sim: Simulator, op: Operation, rid: int = 1):  # noqa: ANN201
    """Send an operation's request; return the decoded result (raises ControllerError on refusal)."""
    answers = sim.handle_robot(op.request(rid).encode(), ADDR)
    assert len(answers) == 1
    return op.result(decode_answer(answers[0]))


def raw(sim: Simulator, command: int, instance: int = 1, attribute: int = 0, service: int = 0x01,
        data: bytes = b"") -> tuple[int, tuple[int, ...], bytes]:
    answers = sim.handle_robot(RequestPacket(1, 7, command, instance, attribute, service, data).encode(), ADDR)
    assert len(answers) == 1
    a = decode_answer(answers[0])
    assert a.service == service | 0x80 and a.request_id == 7
    if a.status:
        assert a.data == b"", "error answers carry no data (§3.3)"
    return a.status, a.added_status, a.data


def refused(sim: Simulator, op: Operation) -> int:
    with pytest.raises(ControllerError) as info:
        run(sim, op)
    return info.value.code or info.value.status


@pytest.fixture
def sim() -> Simulator:
    return Simulator(SimConfig(motion=False))


# -- §11.1 frame checks -----------------------------------------------------------------------------------

def _status_request() -> bytearray:
    return bytearray(read_status().request(3).encode())


def test_short_datagram_is_dropped(sim: Simulator) -> None:
    assert sim.handle_robot(bytes(_status_request()[:31]), ADDR) == []
    assert sim.counters.dropped == 1


def test_bad_identifier_dropped_or_answered() -> None:
    d = _status_request()
    d[0:4] = b"XERC"
    assert Simulator(SimConfig(motion=False)).handle_robot(bytes(d), ADDR) == []
    answer = decode_answer(Simulator(SimConfig(motion=False, bad_identifier="answer")).handle_robot(bytes(d), ADDR)[0])
    assert (answer.status, answer.code, answer.request_id) == (0x1F, 0xE4A6, 3)


@pytest.mark.parametrize("offset, value, code", [
    (4, b"\x21\x00", 0xE4A5),  # header size
    (6, b"\x05\x00", 0xE4A7),  # data size differs from the frame
    (9, b"\x02", 0xE4A3),  # file division on the robot port
    (12, b"\x01\x00\x00\x00", 0xE4A1),  # block number in a request
])
def test_frame_errors(sim: Simulator, offset: int, value: bytes, code: int) -> None:
    d = _status_request()
    d[offset:offset + len(value)] = value
    a = decode_answer(sim.handle_robot(bytes(d), ADDR)[0])
    assert (a.status, a.added_status, a.data) == (0x1F, (code,), b"")


def test_oversized_data_and_ack_on_robot_port(sim: Simulator) -> None:
    d = _status_request() + b"\x00" * 480
    d[6:8] = struct.pack("<H", 480)
    assert decode_answer(sim.handle_robot(bytes(d), ADDR)[0]).code == 0xE49E
    d = _status_request()
    d[10] = 1  # ACK = 1 is never a request on 10040
    assert sim.handle_robot(bytes(d), ADDR) == []


def test_validation_order_and_error_styles(sim: Simulator) -> None:
    assert raw(sim, 0x99)[:2] == (0x1F, (0xA000,))
    assert raw(sim, 0x72, service=0x10, data=b"\0" * 4)[:2] == (0x08, ())  # service before instance
    assert raw(sim, 0x70, instance=9, attribute=9, service=0x0E)[:2] == (0x1F, (0xA001,))  # instance first
    assert raw(sim, 0x70, instance=1, attribute=6, service=0x0E)[:2] == (0x1F, (0xA002,))
    assert raw(sim, 0x72, attribute=1, service=0x01)[:2] == (0x1F, (0xA002,))  # get-all needs attribute 0
    assert raw(sim, 0x72, data=b"x")[:2] == (0x1F, (0xB003,))  # attribute ok, then data length
    cip = Simulator(SimConfig(motion=False, error_style="cip", service_error="added"))
    assert raw(cip, 0x99)[:2] == (0x08, ())
    assert raw(cip, 0x70, instance=9)[:2] == (0x28, ())
    assert raw(cip, 0x72, attribute=3, service=0x0E)[:2] == (0x09, ())
    assert raw(cip, 0x72, service=0x10, data=b"\0" * 4)[:2] == (0x1F, (0xA002,))
    assert sim.counters.refused[(0x99, 0xA000)] == 1


def test_value_range_before_state(sim: Simulator) -> None:
    sim.state.remote = False
    # cycle 7 does not exist: B004 even though remote is off (§11.1 step 13 before 14)
    assert raw(sim, 0x84, instance=2, attribute=1, service=0x10, data=struct.pack("<I", 7))[:2] == (0x1F, (0xB004,))
    assert raw(sim, 0x84, instance=2, attribute=1, service=0x10, data=struct.pack("<I", 1))[:2] == (0x1F, (0x2100,))


# -- reads -----------------------------------------------------------------------------------------------

def test_status_follows_state(sim: Simulator) -> None:
    st = sim.state
    st.set_mode("PLAY", remote=True)
    st.servo, st.hold_external, st.cycle = True, True, "STEP"
    s = run(sim, read_status())
    assert (s.play, s.teach, s.command_remote, s.servo_on, s.hold_external, s.step, s.alarm) == (
        True, False, True, True, True, True, False)
    st.raise_alarm(4107, "OUT OF RANGE")
    st.error = True
    assert run(sim, read_status_word(2)) & 0x30 == 0x30


def test_alarms_newest_first_and_history_categories(sim: Simulator) -> None:
    st = sim.state
    st.clear_alarms()
    for n in range(5):
        st.raise_alarm(1000 + n, f"ALARM {n}", time="2024/05/14 10:0" + str(n), category=AlarmCategory.USER)
    assert [run(sim, read_alarm(slot)).code for slot in (1, 2, 3, 4)] == [1004, 1003, 1002, 1001]
    assert run(sim, read_alarm_history(AlarmCategory.USER, 1)).code == 1004
    assert str(run(sim, read_alarm(1)).name) == "ALARM 4"
    st.clear_alarms()
    assert run(sim, read_alarm(1)).code == 0
    detail = run(sim, read_alarm_history_detail(AlarmCategory.USER, 2))
    assert detail.code == 1003
    for category in AlarmCategory:  # every class answers, empty entries are code 0
        assert run(sim, read_alarm_history(category, 100)).code == 0
    st.raise_alarm(1377, "SERVO", sub_info="[SV#1]", sub_data="[2]")
    assert str(run(sim, read_alarm_detail(1)).sub_code_info) == "[SV#1]"
    assert raw(sim, 0x71, instance=101)[:2] == (0x1F, (0xA001,))


def test_job_axes_positions_and_readings(sim: Simulator) -> None:
    st = sim.state
    st.job.job, st.job.line, st.job.step, st.job.speed_override = b"WELD-A02", 7, 3, 5000
    job = run(sim, read_job(0))
    assert (str(job.name), job.line, job.step, job.speed_override_percent) == ("WELD-A02", 7, 3, 50.0)
    assert run(sim, read_axis_config("R1")).names[:7] == ("S", "L", "U", "R", "B", "T", "")
    assert run(sim, read_axis_config("R1", cartesian=True)).names[:6] == ("X", "Y", "Z", "Rx", "Ry", "Rz")
    r1 = st.group("R1")
    r1.set_pulse([100, 200, 300, 400, 500, 600])
    assert run(sim, read_position("R1")).axes[:6] == (100, 200, 300, 400, 500, 600)
    cart = run(sim, read_position("R1", cartesian=True))
    assert cart.axes[:6] == tuple(r1.cartesian[:6]) and int(cart.frame) == 16
    r1.torque = [1, -2, 3, -4, 5, -6, 0, 0]
    r1.position_error = [9, 8, 7, 6, 5, 4, 0, 0]
    assert run(sim, read_torque("R1")).values[:6] == (1, -2, 3, -4, 5, -6)
    assert run(sim, read_position_error("R1")).values[:2] == (9, 8)
    assert raw(sim, 0x75, instance=2)[:2] == (0x1F, (0xA001,))  # no R2 in this cell
    assert raw(sim, 0x75, instance=6, attribute=6, service=0x0E)[:2] == (0x1F, (0xA001,))
    assert raw(sim, 0x75, instance=1, attribute=6, service=0x0E)[2] == struct.pack("<i", 100)


def test_base_and_station_groups() -> None:
    sim = Simulator(SimConfig(motion=False, base_axes=1, station_axes=2))
    assert run(sim, read_axis_config("B1")).names[:2] == ("1", "")
    assert run(sim, read_axis_config("S1")).names[:3] == ("1", "2", "")
    sim.state.group("S1").set_pulse([1000, -2000])
    assert run(sim, read_position("S1")).axes[:3] == (1000, -2000, 0)
    assert raw(sim, 0x75, instance=111)[:2] == (0x1F, (0xA001,))  # cartesian is robots only


def test_times_system_info_temperatures(sim: Simulator) -> None:
    sim.state.management[1].seconds = 3600 * 5 + 61
    assert str(run(sim, read_management_time(1)).elapsed) == "000005:01'01"
    info = run(sim, read_system_info(11))
    assert str(info.software_version).startswith("YAS") and str(info.model)
    assert str(run(sim, read_system_info(101)).model) == "ARC WELDING"
    assert str(run(sim, read_system_info(12)).model) == ""  # no R2: model NUL (§5.21)
    sim.state.group("R1").encoder_temperature = [40, 41, 42, 43, 44, 45, 0, 0]
    assert run(sim, read_encoder_temperature("R1")).values[:6] == (40, 41, 42, 43, 44, 45)
    sim.state.converter_temperature[1] = 51
    assert run(sim, read_converter_temperature(2)).celsius == 51
    assert run(sim, read_regen_power()) is not None
    assert raw(sim, 0x0413, instance=3, attribute=1)[:2] == (0x1F, (0xA001,))


@pytest.mark.parametrize("model", sorted(MODELS))
def test_model_profiles(model: str) -> None:
    sim = Simulator(SimConfig(model=model, motion=False))
    prof = MODELS[model]
    assert sim.knows(0x8C) is prof.s32 and sim.knows(0x30C) is prof.s32
    assert sim.knows(0x0411) is prof.encoder_temperature
    assert sim.knows(0x0413) is prof.converter_temperature
    if not prof.s32:
        assert raw(sim, 0x8C, instance=0, attribute=1, service=0x0E)[:2] == (0x1F, (0xA000,))
    assert str(run(sim, read_system_info(11)).software_version) == prof.software_version
    assert raw(sim, 0x73, instance=prof.tasks)[0] == 0
    assert raw(sim, 0x73, instance=prof.tasks + 1)[:2] == (0x1F, (0xA001,))
    network = next(a for a in prof.io_areas if a.writable)
    assert run(sim, write_variable(VarType.IO, network.first, 0x81)) is None
    assert sim.state.io[network.first] == 0x81


# -- variables --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("var, index, value", [
    (VarType.B, 5, 200), (VarType.I, 10, -1234), (VarType.D, 20, -7654321), (VarType.R, 3, 12.5),
    (VarType.S, 16, "PART-4711"), (VarType.M, 5, 4321), (VarType.IO, 2701, 0x5A),
])
def test_scalar_write_then_read(sim: Simulator, var: VarType, index: int, value: object) -> None:
    assert run(sim, write_variable(var, index, value)) is None
    back = run(sim, read_variable(var, index))
    assert (str(back) if var is VarType.S else back) == value
    assert sim.counters.writes[-1][0] == f"{var.prefix}{index:0{4 if var is VarType.IO else 3}d}"
    assert sim.counters.executed[(var.single_command(), 0x10)] == 1


def test_write_lenience(sim: Simulator) -> None:
    # attribute 0 + Set_Attribute_All (fizyr), 4-byte slot for a 2-byte I (yrcom)
    assert raw(sim, 0x7B, instance=1, attribute=0, service=0x02, data=struct.pack("<i", -5))[0] == 0
    assert sim.state.i[1] == -5
    assert raw(sim, 0x7B, instance=1, attribute=0, service=0x01)[2] == struct.pack("<h", -5)
    assert raw(sim, 0x7E, instance=2, attribute=1, service=0x10, data=b"AB")[0] == 0  # short S: NUL-padded
    assert raw(sim, 0x7E, instance=2, attribute=1, service=0x0E)[2] == b"AB".ljust(16, b"\0")
    for bad in (b"", b"12345"):
        assert raw(sim, 0x7A, instance=1, attribute=1, service=0x10, data=bad)[:2] == (0x1F, (0xB003,))
    assert raw(sim, 0x7C, instance=1, attribute=1, service=0x10, data=b"12")[:2] == (0x1F, (0xB003,))
    assert raw(sim, 0x7A, instance=100, attribute=1, service=0x0E)[:2] == (0x1F, (0xA001,))
    big = Simulator(SimConfig(motion=False, b_count=200))
    assert raw(big, 0x7A, instance=199, attribute=1, service=0x0E)[0] == 0


def test_s32_is_a_wider_view_of_the_same_table(sim: Simulator) -> None:
    text = "LOT 2024-05-14 / SHIFT B"
    run(sim, write_variable(VarType.S, 1, text, s_width=32))
    assert str(run(sim, read_variable(VarType.S, 1, s_width=32))) == text
    assert str(run(sim, read_variable(VarType.S, 1))) == text[:16]


def test_position_variables(sim: Simulator) -> None:
    sim.state.set_variable("P", 99, None)
    assert raw(sim, 0x7F, instance=99)[:2] == (0x1F, (0xB001,))
    record = struct.pack("<13i", 0, 0, 0, 0, 0, 1000, -2000, 3000, -4000, 5000, -6000, 0, 0)
    assert raw(sim, 0x7F, instance=99, service=0x02, data=record)[0] == 0
    assert raw(sim, 0x7F, instance=99)[2] == record
    assert raw(sim, 0x7F, instance=99, attribute=6, service=0x10, data=struct.pack("<i", 7))[0] == 0
    assert sim.state.p[99][5] == 7
    assert raw(sim, 0x7F, instance=99, service=0x02, data=struct.pack("<13i", 5, *[0] * 12))[:2] == (0x1F, (0xB004,))
    assert raw(sim, 0x7F, instance=1, service=0x02, data=record[:40])[:2] == (0x1F, (0xB003,))
    strict = Simulator(SimConfig(motion=False, p_element_access=False))
    assert raw(strict, 0x7F, instance=1, attribute=1, service=0x0E)[:2] == (0x08, ())
    assert raw(sim, 0x80, instance=5, attribute=2, service=0x10, data=struct.pack("<i", 150000))[0] == 0
    assert sim.state.bp[5] == (0, 150000, 0, 0, 0, 0, 0, 0, 0)
    assert raw(sim, 0x81, instance=5, attribute=2, service=0x0E)[:2] == (0x1F, (0xB001,))
    lenient = Simulator(SimConfig(motion=False, undefined_position_error=None))
    lenient.state.set_variable("EX", 5, None)
    assert raw(lenient, 0x81, instance=5)[2] == bytes(36)


def test_read_only_areas(sim: Simulator) -> None:
    one = b"\x01"
    assert raw(sim, 0x78, instance=1, attribute=1, service=0x10, data=one)[:2] == (0x1F, (0x2110,))
    assert raw(sim, 0x78, instance=8701, attribute=1, service=0x10, data=one)[:2] == (0x1F, (0x2110,))
    assert raw(sim, 0x78, instance=600, attribute=1, service=0x0E)[:2] == (0x1F, (0xA001,))  # no such I/O byte
    assert raw(sim, 0x79, instance=560, attribute=1, service=0x10, data=b"\1\0")[:2] == (0x1F, (0x2110,))
    assert raw(sim, 0x79, instance=999, attribute=1, service=0x0E)[0] == 0
    pseudo = Simulator(SimConfig(motion=False, pseudo_input_writable=True, readonly_write_error=0xA001))
    assert raw(pseudo, 0x78, instance=8701, attribute=1, service=0x10, data=one)[0] == 0
    assert raw(pseudo, 0x78, instance=1, attribute=1, service=0x10, data=one)[:2] == (0x1F, (0xA001,))
    assert sim.counters.writes == []


def test_write_preconditions() -> None:
    sim = Simulator(SimConfig(motion=False, writes_need_remote=True, writes_in_play=False))
    assert refused(sim, write_variable(VarType.B, 1, 1)) == 0x2100
    sim.state.set_mode("PLAY", remote=True)
    assert refused(sim, write_variable(VarType.B, 1, 1)) == 0x2080
    sim.state.set_mode("TEACH")
    assert run(sim, write_variable(VarType.B, 1, 1)) is None


# -- plural (§6) --------------------------------------------------------------------------------------------

def test_plural_read_write_roundtrip(sim: Simulator) -> None:
    assert run(sim, write_plural(VarType.D, 30, [42, -42])) == 2
    assert run(sim, read_plural(VarType.D, 29, 4)) == [sim.state.d[29], 42, -42, sim.state.d[32]]
    assert run(sim, write_plural(VarType.B, 98, [1, 2])) == 2
    assert run(sim, read_plural(VarType.B, 0, 100))[98:] == [1, 2]
    assert [w[0] for w in sim.counters.writes] == ["D030", "D031", "B098", "B099"]
    values = [str(v) for v in run(sim, read_plural(VarType.S, 0, 29))]
    assert values[0] == sim.state.s[0].decode()
    quiet = Simulator(SimConfig(motion=False, plural_write_echo=False))
    assert run(quiet, write_plural(VarType.B, 0, [3, 4])) is None


def test_plural_rules(sim: Simulator) -> None:
    def plural(command: int, instance: int, count: int, body: bytes = b"", service: int = 0x33) -> tuple:
        return raw(sim, command, instance, 0, service, struct.pack("<I", count) + body)[:2]

    assert plural(0x302, 0, 3) == (0x1F, (0xB003,))  # odd B count
    assert plural(0x300, 1, 1) == (0x1F, (0xB003,))  # odd I/O count
    assert plural(0x304, 0, 0) == (0x1F, (0xB003,))
    assert plural(0x304, 0, 119) == (0x1F, (0xB003,))  # over the maximum
    assert plural(0x304, 90, 11) == (0x1F, (0xA001,))  # past D099
    assert plural(0x300, 511, 4) == (0x1F, (0xA001,))  # crosses out of general input
    assert plural(0x301, 558, 2, b"\1\0\2\0", 0x34) == (0, ())
    assert plural(0x301, 559, 2, b"\1\0\2\0", 0x34) == (0x1F, (0x2110,))  # M560 is read-only
    assert plural(0x300, 2701, 2, b"\1\2", 0x34) == (0, ())
    assert plural(0x300, 1, 2, b"\1\2", 0x34) == (0x1F, (0x2110,))
    assert plural(0x304, 0, 2, b"\0" * 7, 0x34) == (0x1F, (0xB003,))  # body shorter than count * 4
    assert raw(sim, 0x304, 0, 1, 0x33, struct.pack("<I", 1))[:2] == (0x1F, (0xA002,))  # attribute must be 0
    assert raw(sim, 0x304, 0, 0, 0x33, b"\1")[:2] == (0x1F, (0xB003,))
    sim.state.set_variable("P", 5, None)
    assert plural(0x307, 4, 2) == (0x1F, (0xB001,))
    cfg = Simulator(SimConfig(motion=False, plural_count_error=0xA101))
    assert raw(cfg, 0x302, 0, 0, 0x33, struct.pack("<I", 3))[:2] == (0x1F, (0xA101,))


def test_unexpected_values_never_crash(sim: Simulator) -> None:
    sim.state.i[0] = 10**9  # a test (or bug) put an impossible value in: the answer is an error, not a crash
    assert raw(sim, 0x7B, instance=0, attribute=1, service=0x0E)[:2] == (0x1F, (0xCFFF,))


def test_duplicates_execute_or_replay() -> None:
    op = write_plural(VarType.B, 0, [9, 9])
    datagram = op.request(5).encode()
    sim = Simulator(SimConfig(motion=False))
    sim.handle_robot(datagram, ADDR)
    sim.handle_robot(datagram, ADDR)
    assert len(sim.counters.writes) == 4  # a stateless controller executes a duplicate again (§10)
    replay = Simulator(SimConfig(motion=False, duplicates="replay"))
    first = replay.handle_robot(datagram, ADDR)
    assert replay.handle_robot(datagram, ADDR) == first
    assert len(replay.counters.writes) == 2
    replay.handle_robot(datagram, ("127.0.0.1", 50001))  # another client: executed
    assert len(replay.counters.writes) == 4


def test_invalid_shift_jis_text_is_sent_raw() -> None:
    sim = Simulator(SimConfig(motion=False, invalid_text=True))
    alarm = run(sim, read_alarm(1))
    assert alarm.code == 1377 and not alarm.name.valid  # the bytes reach the client as they are
    assert raw(sim, 0x7E, instance=6, attribute=1, service=0x0E)[2].startswith(b"\x81\x20\xff\xfe")
    values = run(sim, read_plural(VarType.S, 6, 2))
    assert not values[0].valid and not values[1].valid
