"""Control commands and the controller's rules for them: reset, hold / servo / HLOCK, cycle, message,
START, job select, moves (PROTOCOL.md §5.14-5.19, §5.22-5.23, §3.3, §11.3)."""

from __future__ import annotations

import struct
from typing import TYPE_CHECKING

from .commands import SET_ALL, SET_SINGLE, Spec, fixed, instances, need_size, spec, uint32
from .refusal import RANGE_ERROR, SIZE_ERROR, Refusal
from .state import CYCLES, PLAY, Group, cut

if TYPE_CHECKING:
    from hses_tui.protocol import RequestPacket

    from .simulator import Simulator

HOLD, SERVO, HLOCK = 1, 2, 3
ON, OFF = 1, 2


def _need_remote(sim: "Simulator") -> None:
    if sim.config.control_needs_remote and not sim.state.remote:
        raise Refusal(0x2100)


def _hold_code(sim: "Simulator") -> int | None:
    st = sim.state
    if st.hold_pendant:
        return 0x2020
    if st.hold_external:
        return 0x2040
    if st.hold_command:
        return 0x2050
    return None


def _playback_ready(sim: "Simulator") -> None:
    """START and moves: PLAY, no alarm / error, servo on, no hold (§5.18, §3.3)."""
    st = sim.state
    if st.mode != PLAY:
        raise Refusal(0x2080)
    if st.alarm or st.error:
        raise Refusal(0x2060)
    if not st.servo:
        raise Refusal(0x2070)
    hold = _hold_code(sim)
    if hold:
        raise Refusal(hold)


def _value(sim: "Simulator", req: "RequestPacket", allowed: tuple[int, ...]) -> int:
    value = uint32(req.data)
    if value not in allowed:
        raise Refusal(sim.config.control_value_error)
    return value


def alarm_reset(sim: "Simulator", req: "RequestPacket") -> bytes:
    _value(sim, req, (1,))
    _need_remote(sim)
    st = sim.state
    if req.instance == 1:
        st.reset_alarms()
        sim.counters.controls.append(("reset", 1))
    else:
        st.error = False
        sim.counters.controls.append(("cancel", 1))
    return b""


def hold_servo(sim: "Simulator", req: "RequestPacket") -> bytes:
    value = _value(sim, req, (ON, OFF))
    _need_remote(sim)
    st = sim.state
    on = value == ON
    if req.instance == HOLD:
        st.hold_command = on
        if on:
            st.running = False  # HOLD ON stops playback; HOLD OFF does not restart it (§5.15)
            sim.motion.stop()
        sim.counters.controls.append(("hold", on))
    elif req.instance == SERVO:
        if on and (st.alarm or st.error):
            raise Refusal(0x2060)
        st.set_servo(on)
        if not on:
            sim.motion.stop()
        sim.counters.controls.append(("servo", on))
    else:
        st.hlock = on
        sim.counters.controls.append(("hlock", on))
    return b""


def set_cycle(sim: "Simulator", req: "RequestPacket") -> bytes:
    value = _value(sim, req, (1, 2, 3))
    _need_remote(sim)
    sim.state.cycle = CYCLES[value - 1]
    sim.counters.controls.append(("cycle", sim.state.cycle))
    return b""


def show_message(sim: "Simulator", req: "RequestPacket") -> bytes:
    if not 1 <= len(req.data) <= 32:
        raise Refusal(SIZE_ERROR)
    _need_remote(sim)
    sim.state.pendant_message = cut(req.data)
    sim.counters.controls.append(("message", sim.state.pendant_message))
    return b""


def start_job(sim: "Simulator", req: "RequestPacket") -> bytes:
    _value(sim, req, (1,))
    _need_remote(sim)
    _playback_ready(sim)
    st = sim.state
    if not st.job.job or sim.motion.program(st.job.job) is None:
        raise Refusal(0x4060)  # "set an execution job"
    if not st.running:
        sim.motion.start()
    sim.counters.controls.append(("start", st.job.job))
    return b""


_BAD_NAME = set(b'\\/:*?"<>|. ') | set(range(0x20))


def select_job(sim: "Simulator", req: "RequestPacket") -> bytes:
    need_size(req.data, 36)
    name = cut(req.data[:32])
    line = struct.unpack_from("<I", req.data, 32)[0]
    if line > 9999:
        raise Refusal(RANGE_ERROR)
    if not name or any(b in _BAD_NAME for b in name):
        raise Refusal(0x4190)  # ".JBI" in the name is refused like any bad character [H yrcom]
    _need_remote(sim)
    st = sim.state
    if st.running:
        raise Refusal(0x2010)
    stored = sim.motion.find_job(name)
    if stored is None:
        raise Refusal(0x4040)
    task = st.tasks[0 if req.instance == 1 else req.instance - 10]
    sim.motion.select(task, stored, line)
    sim.counters.controls.append(("select", stored.decode(st.encoding, errors="replace")))
    return b""


def _select_ok(sim: "Simulator", instance: int) -> bool:
    return instance == 1 or 10 <= instance < 10 + len(sim.state.tasks)


# -- moves (§5.22, §5.23) -----------------------------------------------------------------------------------

def _move_checks(sim: "Simulator", robot: int, station: int, speed_class: int, speed: int) -> Group:
    st = sim.state
    if robot and station:
        raise Refusal(0xB008)  # robot and station cannot move in one command [M]
    if speed_class not in (0, 1, 2):
        raise Refusal(0xB009)
    if speed <= 0:
        raise Refusal(0xB00A)
    kind, number = ("R", robot) if robot else ("S", station)
    group = next((g for g in st.groups if g.kind == kind and g.number == number), None)
    if group is None:
        raise Refusal(0xB008 if not robot and not station else 0x3370)
    return group


def _move_state(sim: "Simulator") -> None:
    _need_remote(sim)
    _playback_ready(sim)
    if sim.state.running:
        raise Refusal(0x2010)


def move_cartesian(sim: "Simulator", req: "RequestPacket") -> bytes:
    need_size(req.data, 104)
    w = struct.unpack("<26i", req.data)
    robot, station, speed_class, speed, coordinate = w[0:5]
    group = _move_checks(sim, robot, station, speed_class, speed)
    if group.kind != "R":
        raise Refusal(0x3370)
    if coordinate not in (16, 17, 18, 19):
        raise Refusal(0xB00B)
    figure, _ext, tool, user = w[13], w[14], w[15], w[16]
    if not 0 <= figure <= 0xFF:
        raise Refusal(0xB00C)
    if not 0 <= tool <= 63:
        raise Refusal(0xB00D)
    if coordinate == 18 and not 1 <= user <= 63:  # 18 = user frame in the move's coordinate field (§4.2 trap)
        raise Refusal(0xB00E)
    _move_state(sim)
    target = list(w[5:11])
    if req.instance == 3:  # straight incremental
        target = [a + b for a, b in zip(group.cartesian[:6], target)]
    # Frames other than base are treated as base: the simulator has no tool / user frames.
    sim.motion.move(group, cartesian=target, figure=figure, tool=tool)
    sim.counters.controls.append(("move_cartesian", tuple(target)))
    return b""


def move_pulse(sim: "Simulator", req: "RequestPacket") -> bytes:
    need_size(req.data, 88)
    w = struct.unpack("<22i", req.data)
    robot, station, speed_class, speed = w[0:4]
    group = _move_checks(sim, robot, station, speed_class, speed)
    tool = w[12]
    if not 0 <= tool <= 63:
        raise Refusal(0xB00D)
    _move_state(sim)
    target = list(w[4:12]) if group.kind == "R" else list(w[16:22]) + [0, 0]
    sim.motion.move(group, pulse=target, tool=tool if group.kind == "R" else None)
    sim.counters.controls.append(("move_pulse", tuple(target)))
    return b""


def commands(sim: "Simulator") -> dict[int, Spec]:
    single = (SET_SINGLE,)
    return {
        0x82: spec(single, instances((1, 2)), fixed(1), alarm_reset, "control"),
        0x83: spec(single, instances((1, 3)), fixed(1), hold_servo, "control"),
        0x84: spec(single, instances((2, 2)), fixed(1), set_cycle, "control"),
        0x85: spec(single, instances((1, 1)), fixed(1), show_message, "control"),
        0x86: spec(single, instances((1, 1)), fixed(1), start_job, "control"),
        0x87: spec((SET_ALL,), _select_ok, fixed(0), select_job, "control"),
        0x8A: spec((SET_ALL,), instances((1, 3)), fixed(1), move_cartesian, "control"),
        0x8B: spec((SET_ALL,), instances((1, 2)), fixed(1), move_pulse, "control"),
    }
