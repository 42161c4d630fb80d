"""Monitoring reads: alarms, status, job, axes, positions, torque, times, system info, temperatures
(PROTOCOL.md §5.1-5.8, §5.20-5.21, §5.25-5.27, 0x30A/0x30B)."""

from __future__ import annotations

import struct
from typing import TYPE_CHECKING

from .commands import (GET_ALL, GET_SINGLE, Spec, all_or_single, int32s, instances, one_or_all, pick, spec)
from .state import ACTIVE_SLOTS, CATEGORIES, EMPTY_ALARM, HISTORY_SIZE, AlarmRecord, Group, fit

if TYPE_CHECKING:
    from hses_tui.protocol import RequestPacket

    from .simulator import Simulator

READ = (GET_ALL, GET_SINGLE)


# -- alarms -------------------------------------------------------------------------------------------

def _active(sim: "Simulator", slot: int) -> AlarmRecord:
    alarms = sim.state.alarms
    return alarms[slot - 1] if slot <= len(alarms) else EMPTY_ALARM


def _history_ok(sim: "Simulator", instance: int) -> bool:
    return any(c + 1 <= instance <= c + HISTORY_SIZE for c in CATEGORIES)


def _history(sim: "Simulator", instance: int) -> AlarmRecord:
    category = instance // 1000 * 1000
    entries = sim.state.history[category]
    n = instance - category
    return entries[n - 1] if n <= len(entries) else EMPTY_ALARM


def _alarm_answer(rec: AlarmRecord, req: "RequestPacket", extended: bool) -> bytes:
    if req.service == GET_ALL:
        return rec.record(extended)
    return rec.element(req.attribute)


def read_alarm(sim: "Simulator", req: "RequestPacket") -> bytes:
    return _alarm_answer(_active(sim, req.instance), req, False)


def read_alarm_history(sim: "Simulator", req: "RequestPacket") -> bytes:
    return _alarm_answer(_history(sim, req.instance), req, False)


def read_alarm_detail(sim: "Simulator", req: "RequestPacket") -> bytes:
    return _alarm_answer(_active(sim, req.instance), req, True)


def read_alarm_history_detail(sim: "Simulator", req: "RequestPacket") -> bytes:
    return _alarm_answer(_history(sim, req.instance), req, True)


# -- status and job -----------------------------------------------------------------------------------

def read_status(sim: "Simulator", req: "RequestPacket") -> bytes:
    return pick(struct.pack("<II", *sim.state.status_words()), req.service, req.attribute, (4, 4))


def _task_ok(sim: "Simulator", instance: int) -> bool:
    return 1 <= instance <= len(sim.state.tasks)


def read_job(sim: "Simulator", req: "RequestPacket") -> bytes:
    task = sim.state.tasks[req.instance - 1]
    record = fit(task.job, 32) + struct.pack("<III", task.line, task.step, task.speed_override)
    return pick(record, req.service, req.attribute, (32, 4, 4, 4))


# -- axes and positions (instances §5.5-5.8) ------------------------------------------------------------

def _group(sim: "Simulator", instance: int) -> Group | None:
    return sim.state.group_by_instance(instance % 100 if instance > 100 else instance)


def _pulse_group_ok(sim: "Simulator", instance: int) -> bool:
    return instance <= 44 and _group(sim, instance) is not None


def _axis_config_ok(sim: "Simulator", instance: int) -> bool:
    if instance > 100:  # 101-108 robot cartesian, 111-118 base cartesian
        g = _group(sim, instance)
        return g is not None and g.kind in ("R", "B") and instance <= 118
    return _pulse_group_ok(sim, instance)


def _position_ok(sim: "Simulator", instance: int) -> bool:
    if instance > 100:  # cartesian is robots only, base frame (§5.6)
        g = _group(sim, instance)
        return g is not None and g.kind == "R" and instance <= 108
    return _pulse_group_ok(sim, instance)


def read_axis_config(sim: "Simulator", req: "RequestPacket") -> bytes:
    g = _group(sim, req.instance)
    assert g is not None
    names = g.cartesian_names if req.instance > 100 else g.axis_names
    return pick(b"".join(fit(n, 4) for n in names), req.service, req.attribute, (4,) * 8)


def position_record(g: Group, cartesian: bool) -> bytes:
    if cartesian:
        head = (16, g.figure, g.tool, g.user_frame, g.extended_figure)
        return int32s([*head, *g.cartesian[:8]])
    return int32s([0, 0, g.tool, 0, 0, *g.pulse[:8]])


def read_position(sim: "Simulator", req: "RequestPacket") -> bytes:
    g = _group(sim, req.instance)
    assert g is not None
    answer = pick(position_record(g, req.instance > 100), req.service, req.attribute, (4,) * 13)
    return answer[:sim.config.position_answer_size]  # 44/48: no axes 7/8 (§4.2)


def _axis_values(values: list[int], req: "RequestPacket") -> bytes:
    return pick(int32s(values[:8]), req.service, req.attribute, (4,) * 8)


def read_position_error(sim: "Simulator", req: "RequestPacket") -> bytes:
    return _axis_values(_group(sim, req.instance).position_error, req)  # type: ignore[union-attr]


def read_torque(sim: "Simulator", req: "RequestPacket") -> bytes:
    answer = _axis_values(_group(sim, req.instance).torque, req)  # type: ignore[union-attr]
    return answer[:sim.config.torque_answer_size]  # 24/28 bytes: the dissector and fs100 accept them (§5.8)


def _one_element(sim: "Simulator", req: "RequestPacket", record: bytes) -> bytes:
    """0x0411/0x0413 with 0x0E: the whole record, or its first element (temperature_single_element)."""
    if req.service == GET_SINGLE and sim.config.temperature_single_element:
        return record[:4]
    return record


def read_encoder_temperature(sim: "Simulator", req: "RequestPacket") -> bytes:
    record = int32s(_group(sim, req.instance).encoder_temperature[:8])  # type: ignore[union-attr]
    return _one_element(sim, req, record)


def read_regen_power(sim: "Simulator", req: "RequestPacket") -> bytes:
    st = sim.state
    out = struct.pack("<IBBxx", st.regen_mask, st.regen_status, st.regen_unit)
    for today, yesterday, total in st.regen_values[:8]:
        out += struct.pack("<iii", today, yesterday, total)
    return out


def _board_ok(sim: "Simulator", instance: int) -> bool:
    return 1 <= instance <= len(sim.state.converter_temperature)


def read_converter_temperature(sim: "Simulator", req: "RequestPacket") -> bytes:
    return _one_element(sim, req, int32s([sim.state.converter_temperature[req.instance - 1], 0, 0, 0, 0, 0]))


# -- management time and system info (§5.20, §5.21) -----------------------------------------------------

def _management_ok(sim: "Simulator", instance: int) -> bool:
    return instance in sim.state.management


def read_management_time(sim: "Simulator", req: "RequestPacket") -> bytes:
    mt = sim.state.management[req.instance]
    record = pick(fit(mt.start, 16) + fit(mt.elapsed(), 12), req.service, req.attribute, (16, 12))
    if req.service == GET_ALL:
        record = record.ljust(sim.config.management_time_size, b"\x00")  # §5.20: 28 or more
    return record


def _system_ok(sim: "Simulator", instance: int) -> bool:
    return instance in sim.state.system_info


def read_system_info(sim: "Simulator", req: "RequestPacket") -> bytes:
    ver, model, param = sim.state.system_info[req.instance]
    return pick(fit(ver, 24) + fit(model, 16) + fit(param, 8), req.service, req.attribute, (24, 16, 8))


def commands(sim: "Simulator") -> dict[int, Spec]:
    """The read commands this model knows."""
    prof = sim.state.profile
    table = {
        0x70: spec(READ, instances((1, ACTIVE_SLOTS)), all_or_single(5), read_alarm),
        0x71: spec(READ, _history_ok, all_or_single(5), read_alarm_history),
        0x72: spec(READ, instances((1, 1)), all_or_single(2), read_status),
        0x73: spec(READ, _task_ok, all_or_single(4), read_job),
        0x74: spec(READ, _axis_config_ok, all_or_single(8), read_axis_config),
        0x75: spec(READ, _position_ok, all_or_single(13), read_position),
        0x76: spec(READ, _pulse_group_ok, all_or_single(8), read_position_error),
        0x77: spec(READ, _pulse_group_ok, all_or_single(8), read_torque),
        0x88: spec(READ, _management_ok, all_or_single(2), read_management_time),
        0x89: spec(READ, _system_ok, all_or_single(3), read_system_info),
        0x30A: spec(READ, instances((1, ACTIVE_SLOTS)), all_or_single(8), read_alarm_detail),
        0x30B: spec(READ, _history_ok, all_or_single(8), read_alarm_history_detail),
    }
    if prof.encoder_temperature:
        table[0x0411] = spec(READ, _pulse_group_ok, one_or_all, read_encoder_temperature)
    if prof.regen_power:
        table[0x0412] = spec((GET_ALL,), instances((1, 1)), one_or_all, read_regen_power)
    if prof.converter_temperature:
        table[0x0413] = spec(READ, _board_ok, one_or_all, read_converter_temperature)
    return table
