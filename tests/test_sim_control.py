"""Control commands obey the controller's rules; jobs run, axes move with time; seeded determinism."""

from __future__ import annotations

import struct

import pytest

from hses_tui.protocol import (CartesianTarget, ControllerError, Cycle, MoveKind, Speed, SpeedClass, alarm_reset,
                               decode_answer, error_cancel, move_cartesian, move_pulse, read_job, read_position,
                               read_status, select_job, set_cycle, set_hlock, set_hold, set_servo, set_servo_raw,
                               show_message, start_job)
from hses_tui.protocol.operation import Operation
from hses_tui.sim import SimConfig, Simulator
from hses_tui.sim.seed import job_file

ADDR = ("127.0.0.1", 50000)


def run(sim: Simulator, op: Operation):  # noqa: ANN201
    answers = sim.handle_robot(op.request(1).encode(), ADDR)
    assert len(answers) == 1
    return op.result(decode_answer(answers[0]))


def code(sim: Simulator, op: Operation) -> int:
    with pytest.raises(ControllerError) as info:
        run(sim, op)
    return info.value.code


def ready(**overrides: object) -> Simulator:
    """PLAY + remote + servo ON, no alarm, MASTER selected, time frozen."""
    sim = Simulator(SimConfig(motion=False, **overrides))
    sim.state.set_mode("PLAY", remote=True)
    sim.state.servo = True
    sim.state.clear_alarms()
    return sim


def test_control_needs_remote() -> None:
    sim = ready()
    sim.state.remote = False
    for op in (alarm_reset(), set_hold(True), set_servo(False), set_cycle(Cycle.STEP), show_message("HI"),
               start_job(), select_job("HOME")):
        assert code(sim, op) == 0x2100, op.label
    assert sim.counters.controls == []
    relaxed = Simulator(SimConfig(motion=False, control_needs_remote=False))
    assert run(relaxed, show_message("HI")) is None


def test_start_preconditions_in_order() -> None:
    sim = ready()
    st = sim.state
    st.set_mode("TEACH")
    assert code(sim, start_job()) == 0x2080
    st.set_mode("PLAY")
    st.raise_alarm(4107, "OUT OF RANGE")
    assert code(sim, start_job()) == 0x2060
    st.clear_alarms()
    st.error = True
    assert code(sim, start_job()) == 0x2060
    st.error = False
    st.servo = False
    assert code(sim, start_job()) == 0x2070
    st.servo = True
    for attr, expected in (("hold_pendant", 0x2020), ("hold_external", 0x2040), ("hold_command", 0x2050)):
        setattr(st, attr, True)
        assert code(sim, start_job()) == expected
        setattr(st, attr, False)
    st.job.job = b""
    assert code(sim, start_job()) == 0x4060
    st.job.job = b"MASTER"
    assert run(sim, start_job()) is None
    assert st.running and run(sim, read_status()).running
    assert sim.counters.controls[-1] == ("start", b"MASTER")


def test_hold_servo_and_hlock() -> None:
    sim = ready()
    st = sim.state
    run(sim, start_job())
    run(sim, set_hold(True))
    s = run(sim, read_status())
    assert s.hold_command and not s.running  # HOLD ON clears running (§5.15)
    run(sim, set_hold(False))
    assert not st.hold_command and not st.running  # HOLD OFF does not restart
    run(sim, start_job())
    run(sim, set_servo(False))
    assert not st.servo and not st.running
    st.raise_alarm(1377, "SERVO POWER SUPPLY ERROR")
    assert code(sim, set_servo(True)) == 0x2060
    run(sim, set_hlock(True))
    assert st.hlock
    assert code(sim, set_servo_raw(3)) == 0xB004
    assert code(ready(control_value_error=0x1010), set_servo_raw(3)) == 0x1010
    assert ("servo", False) in sim.counters.controls and ("hold", True) in sim.counters.controls


def test_reset_cancel_cycle_message() -> None:
    sim = ready()
    st = sim.state
    st.raise_alarm(4107, "OUT OF RANGE")
    st.raise_alarm(20, "CPU COMMUNICATION ERROR", resettable=False)
    st.error = True
    run(sim, alarm_reset())
    assert [a.code for a in st.alarms] == [20]  # only resettable alarms clear
    run(sim, error_cancel())
    assert not st.error
    for cycle, name in ((Cycle.STEP, "STEP"), (Cycle.ONE_CYCLE, "ONE_CYCLE"), (Cycle.AUTO, "AUTO")):
        run(sim, set_cycle(cycle))
        assert st.cycle == name and run(sim, read_status()).cycle == cycle
    run(sim, show_message("PART OK - NEXT CYCLE"))
    assert st.pendant_message == b"PART OK - NEXT CYCLE"
    bad = sim.handle_robot(struct.pack("<4sHHBBBBI8sHHBBH", b"YERC", 32, 0, 3, 1, 0, 2, 0, b"99999999",
                                       0x85, 1, 1, 0x10, 0), ADDR)
    assert decode_answer(bad[0]).code == 0xB003  # empty message


def test_select_job_rules() -> None:
    sim = ready()
    st = sim.state
    assert code(sim, select_job("NOSUCH")) == 0x4040
    run(sim, select_job("weld-a01", line=3))  # case-insensitive; stored spelling kept
    job = run(sim, read_job(0))
    assert (str(job.name), job.line) == ("WELD-A01", 3)
    assert job.step >= 1  # steps follow the job's MOV instructions
    run(sim, select_job("HOME", task=2))
    assert st.tasks[2].job == b"HOME"
    dotted = bytearray(select_job("HOME").request(1).encode())
    dotted[32:40] = b"HOME.JBI"
    assert decode_answer(sim.handle_robot(bytes(dotted), ADDR)[0]).code == 0x4190
    attr = bytearray(select_job("HOME").request(1).encode())
    attr[28] = 1
    assert decode_answer(sim.handle_robot(bytes(attr), ADDR)[0]).code == 0xA002  # [H] moto-hses
    run(sim, start_job())
    assert code(sim, select_job("WELD-A02")) == 0x2010


def test_moves_update_positions() -> None:
    sim = ready()
    r1 = sim.state.group("R1")
    run(sim, move_pulse(MoveKind.LINK_ABSOLUTE, [12345, -23456, 34567, -4567, 56789, -6789],
                        Speed(SpeedClass.PERCENT, 2500)))
    assert run(sim, read_position("R1")).axes[:6] == (12345, -23456, 34567, -4567, 56789, -6789)
    target = CartesianTarget((485123, -12500, 310002), (1800000, -5000, 901234))
    run(sim, move_cartesian(MoveKind.STRAIGHT_ABSOLUTE, target, Speed(SpeedClass.V, 1000)))
    assert run(sim, read_position("R1", cartesian=True)).axes[:6] == (485123, -12500, 310002, 1800000, -5000, 901234)
    step = CartesianTarget((1000, 0, -1000), (0, 0, 0))
    run(sim, move_cartesian(MoveKind.STRAIGHT_INCREMENTAL, step, Speed(SpeedClass.V, 1000)))
    assert r1.cartesian[:3] == [486123, -12500, 309002]
    assert run(sim, read_position("R1")).axes[0] == r1.pulse[0]  # pulses follow the cartesian move
    assert not sim.state.running
    kinds = [c[0] for c in sim.counters.controls]
    assert kinds == ["move_pulse", "move_cartesian", "move_cartesian"]


def test_move_refusals() -> None:
    sim = ready(station_axes=2)
    words = [1, 1, 0, 100] + [0] * 18
    both = sim.handle_robot(struct.pack("<4sHHBBBBI8sHHBBH", b"YERC", 32, 88, 3, 1, 0, 3, 0, b"99999999",
                                        0x8B, 1, 1, 0x02, 0) + struct.pack("<22i", *words), ADDR)
    assert decode_answer(both[0]).code == 0xB008  # robot and station in one move (§5.22)
    sim.state.servo = False
    assert code(sim, move_pulse(MoveKind.LINK_ABSOLUTE, [0] * 6, Speed(SpeedClass.PERCENT, 100))) == 0x2070
    sim.state.servo = True
    assert code(sim, move_pulse(MoveKind.LINK_ABSOLUTE, [0] * 6, Speed(SpeedClass.PERCENT, 100),
                                robot_group=2)) == 0x3370
    run(sim, move_pulse(MoveKind.LINK_ABSOLUTE, [], Speed(SpeedClass.PERCENT, 100), robot_group=0, station_group=1,
                        station_axes=[900, -900]))
    assert sim.state.group("S1").pulse[:2] == [900, -900]


# -- time ------------------------------------------------------------------------------------------------

def test_running_job_moves_axes_and_lines() -> None:
    sim = ready()
    st = sim.state
    run(sim, select_job("WELD-A01"))
    run(sim, start_job())
    before, lines = list(st.group("R1").pulse), set()
    for _ in range(40):
        sim.tick(0.25)
        lines.add(st.job.line)
    assert st.running and len(lines) > 3 and st.group("R1").pulse != before
    assert any(st.group("R1").torque) and st.management[110].seconds > 0
    run(sim, set_hold(True))
    frozen = (st.job.line, list(st.group("R1").pulse))
    sim.tick(2.0)
    assert (st.job.line, st.group("R1").pulse) == frozen  # held: nothing moves


def test_cycles_step_one_cycle_auto() -> None:
    sim = ready()
    st = sim.state
    run(sim, select_job("HOME"))
    run(sim, set_cycle(Cycle.STEP))
    run(sim, start_job())
    for _ in range(50):
        if not st.running:
            break
        sim.tick(0.1)
    prog = sim.motion.program(b"HOME")
    assert not st.running and st.job.line == 2  # STEP: NOP, one move (line 1), then stop before line 2
    assert st.group("R1").pulse[:6] == prog.targets[1][:6]
    run(sim, set_cycle(Cycle.ONE_CYCLE))
    run(sim, start_job())
    for _ in range(200):
        sim.tick(0.1)
    assert not st.running and st.job.line == len(prog.lines) - 1  # stopped at END
    run(sim, set_cycle(Cycle.AUTO))
    run(sim, start_job())  # START at END runs again from the top, and AUTO keeps looping
    for _ in range(200):
        sim.tick(0.1)
    assert st.running


def test_call_job_enters_and_returns() -> None:
    sim = ready()
    st = sim.state
    run(sim, select_job("MASTER"))
    run(sim, set_cycle(Cycle.ONE_CYCLE))
    run(sim, start_job())
    seen = []
    for _ in range(2000):
        sim.tick(0.1)
        if not seen or seen[-1] != st.job.job:
            seen.append(st.job.job)
        if not st.running:
            break
    # MASTER calls HOME, WELD-A01..A05, HOME and returns after each; 1 CYCLE stops at MASTER's END
    assert seen == [b"MASTER", b"HOME", b"MASTER", *[x for n in range(1, 6) for x in (f"WELD-A0{n}".encode(),
                                                                                    b"MASTER")],
                    b"HOME", b"MASTER"]
    assert not st.running and st.job.line == len(sim.motion.program(b"MASTER").lines) - 1


def test_uploaded_job_is_selectable_and_runs() -> None:
    sim = ready()
    import random

    sim.state.files.put("MYJOB.JBI", job_file("MYJOB", 3, random.Random(1)))
    run(sim, select_job("MYJOB"))
    run(sim, start_job())
    sim.tick(0.5)
    assert sim.state.running and sim.state.job.job == b"MYJOB"


def test_cartesian_tracks_pulses_while_moving() -> None:
    sim = Simulator(SimConfig(motion=True))
    sim.state.set_mode("PLAY", remote=True)
    sim.state.servo = True
    run(sim, move_pulse(MoveKind.LINK_ABSOLUTE, [1000] * 6, Speed(SpeedClass.PERCENT, 1000)))
    assert sim.state.running  # the move takes time when motion is on
    sim.tick(0.3)
    r1 = sim.state.group("R1")
    mid = run(sim, read_position("R1")).axes[:6]
    assert mid != (1000,) * 6
    assert run(sim, read_position("R1", cartesian=True)).axes[0] == r1.cartesian[0]
    for _ in range(20):
        sim.tick(0.1)
    assert run(sim, read_position("R1")).axes[:6] == (1000,) * 6 and not sim.state.running
    run(sim, move_pulse(MoveKind.LINK_ABSOLUTE, [-1000] * 6, Speed(SpeedClass.PERCENT, 1000)))
    sim.tick(0.3)
    run(sim, set_hold(True))  # HOLD stops the move where it is
    stopped = list(r1.pulse)
    sim.tick(2.0)
    assert r1.pulse == stopped and -1000 < stopped[0] < 1000


def test_scheduled_actions_run_with_time() -> None:
    sim = ready()
    run(sim, start_job())
    sim.after(1.0, lambda st: st.raise_alarm(4107, "OUT OF RANGE (ABSO DATA)"))
    sim.tick(0.5)
    assert not sim.state.alarms and sim.state.running
    sim.tick(0.6)
    assert [a.code for a in sim.state.alarms] == [4107] and not sim.state.running  # an alarm stops playback
    sim.tick(5.0)
    assert len(sim.state.alarms) == 1  # once


def test_demo_is_lively() -> None:
    sim = Simulator(SimConfig.demo_preset())
    st = sim.state
    s = run(sim, read_status())
    assert s.play and s.command_remote and s.servo_on and s.running and s.auto_continuous
    assert sum(1 for c in st.history if st.history[c]) >= 3
    pulses = list(st.group("R1").pulse)
    sim.tick(1.0)
    assert st.group("R1").pulse != pulses
    for _ in range(60):  # the demo's wire-stick alarm comes and goes, and the job restarts
        sim.tick(1.0)
    assert any(a.code == 8001 for a in st.history[2000])
    for _ in range(15):
        sim.tick(1.0)
    assert not st.alarms and st.running
    parts = st.d[0]
    for _ in range(3000):  # a whole MASTER cycle finishes: the part counter D000 counts it
        sim.tick(0.2)
        if st.d[0] != parts:
            break
    assert st.d[0] == parts + 1


def _snapshot(sim: Simulator) -> list[bytes]:
    requests = [(0x72, 1, 0, 1), (0x73, 1, 0, 1), (0x75, 1, 0, 1), (0x75, 101, 0, 1), (0x71, 1, 0, 1),
                (0x71, 1001, 0, 1), (0x304, 0, 0, 0x33, struct.pack("<I", 20)), (0x307, 0, 0, 0x33,
                                                                               struct.pack("<I", 9))]
    from hses_tui.protocol import RequestPacket

    out = []
    for cmd, inst, attr, svc, *data in requests:
        out += sim.handle_robot(RequestPacket(1, 1, cmd, inst, attr, svc, data[0] if data else b"").encode(), ADDR)
    return out + [sim.state.files.get(n) or b"" for n in sim.state.files.names()]


def test_same_config_same_state() -> None:
    assert _snapshot(Simulator(SimConfig(seed=3, motion=False))) == _snapshot(Simulator(SimConfig(seed=3,
                                                                                                  motion=False)))
    assert _snapshot(Simulator(SimConfig(seed=3, motion=False))) != _snapshot(Simulator(SimConfig(seed=4,
                                                                                                  motion=False)))
    a, b = Simulator(SimConfig.demo_preset(seed=1)), Simulator(SimConfig.demo_preset(seed=1))
    for _ in range(30):
        a.tick(0.1)
        b.tick(0.1)
    assert _snapshot(a) == _snapshot(b)
