"""Time in the simulator: jobs running line by line, axes moving, moves, hour meters, demo alarms (§11.3)."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from .state import AUTO, ONE_CYCLE, STEP, USER_SYSTEM, Group, Task

if TYPE_CHECKING:
    from .simulator import Simulator

_POINT = re.compile(rb"^C(\d{5})=(.*)$")
MOVE_SECONDS = 1.2  # one MOV instruction at 100 % override
OTHER_SECONDS = 0.3
MAX_CALL_DEPTH = 8
DEMO_ALARM_PERIOD = 90.0
DEMO_ALARM_LENGTH = 8.0


@dataclass
class JobProgram:
    """A job as the controller runs it: instruction lines 0 (NOP) .. END, steps, taught points."""

    lines: list[bytes]
    steps: list[int]  # step number at each line (moves counted so far)
    targets: list[list[int] | None]  # pulse target of the move on each line (None = not a move)

    @classmethod
    def parse(cls, text: bytes) -> "JobProgram | None":
        rows = [r.strip() for r in text.replace(b"\r\n", b"\n").split(b"\n")]
        try:
            start = rows.index(b"NOP")
            end = rows.index(b"END", start)
        except ValueError:
            return None
        points: dict[bytes, list[int]] = {}
        for row in rows[:start]:
            m = _POINT.match(row)
            if m:
                try:
                    points[b"C" + m.group(1)] = [int(v) for v in m.group(2).split(b",")[:8]]
                except ValueError:
                    continue
        lines = rows[start:end + 1]
        steps, targets, step = [], [], 0
        for line in lines:
            target = None
            if line.startswith(b"MOV"):
                step += 1
                parts = line.split()
                target = points.get(parts[1]) if len(parts) > 1 else None
                target = target or [0] * 6
            steps.append(step)
            targets.append(target)
        return cls(lines, steps, targets)


@dataclass
class Move:
    """A 0x8A / 0x8B move in progress (when motion is on)."""

    group: Group
    start_pulse: list[int]
    end_pulse: list[int]
    end_cartesian: list[int] | None
    duration: float
    elapsed: float = 0.0


@dataclass
class Motion:
    """Advances the controller with time; owned by the Simulator."""

    sim: "Simulator"
    _programs: dict[bytes, tuple[bytes, JobProgram | None]] = field(default_factory=dict)
    _move: Move | None = None
    _line_time: float = 0.0
    _line_start: list[int] | None = None
    _demo_alarm_at: float = 40.0
    _demo_clear_at: float | None = None
    _calls: list[tuple[bytes, int]] = field(default_factory=list)  # (job, return line) of CALL JOB

    # -- jobs -------------------------------------------------------------------------------------------
    def find_job(self, name: bytes) -> bytes | None:
        """Stored spelling of a job in the file store (case-insensitive), or None."""
        stored = self.sim.state.files.stored_name(name + b".JBI")
        return stored[:-4] if stored else None

    def program(self, name: bytes) -> JobProgram | None:
        data = self.sim.state.files.get(name + b".JBI")
        if data is None:
            return None
        cached = self._programs.get(name.upper())
        if cached and cached[0] is data:
            return cached[1]
        prog = JobProgram.parse(data)
        self._programs[name.upper()] = (data, prog)
        return prog

    def select(self, task: Task, name: bytes, line: int) -> None:
        prog = self.program(name)
        task.job = name
        if prog is not None:
            line = min(line, len(prog.lines) - 1)
            task.step = prog.steps[line]
        else:
            task.step = 0
        task.line = line
        self._line_time = 0.0
        self._line_start = None
        if task is self.sim.state.job:
            self._calls.clear()

    def start(self) -> None:
        st = self.sim.state
        prog = self.program(st.job.job)
        if prog is not None and st.job.line >= len(prog.lines) - 1 and not self._calls:
            self.select(st.job, st.job.job, 0)  # START at END runs the job again from the top
        st.running = True
        self._line_time = 0.0
        self._line_start = None

    def stop(self) -> None:
        self._move = None

    # -- moves (0x8A / 0x8B) ------------------------------------------------------------------------------
    def move(self, group: Group, pulse: list[int] | None = None, cartesian: list[int] | None = None,
             figure: int | None = None, tool: int | None = None) -> None:
        if figure is not None:
            group.figure = figure
        if tool is not None:
            group.tool = tool
        end_pulse = list(group.pulse)
        if cartesian is not None:
            end_pulse[:6] = Group.pulse_for(cartesian)
        if pulse is not None:
            end_pulse = [int(v) for v in pulse[:8]]
        if not self.sim.config.motion:
            self._finish(group, end_pulse, cartesian)
            return
        self._move = Move(group, list(group.pulse), end_pulse, cartesian, MOVE_SECONDS)
        self.sim.state.running = True

    @staticmethod
    def _finish(group: Group, end_pulse: list[int], cartesian: list[int] | None) -> None:
        group.set_pulse(end_pulse)
        if cartesian is not None:
            group.set_cartesian(cartesian)

    # -- time -------------------------------------------------------------------------------------------
    def tick(self, dt: float) -> None:
        if dt <= 0:
            return
        st = self.sim.state
        st.clock += dt
        self._hour_meters(dt)
        if self._move is not None and not st.running:
            self._move = None  # an alarm, HOLD or servo OFF stopped the move where it was
        if self._move is not None:
            self._advance_move(dt)
        elif st.running:
            self._advance_job(dt)
        self._readings()
        if self.sim.config.demo:
            self._demo_alarms()

    def _hour_meters(self, dt: float) -> None:
        """0x88 meters (§5.20): 1 control power always; 10-44 servo power; 1xx playback, 2xx motion,
        3xx operation while a job or move runs."""
        st = self.sim.state
        for inst, meter in st.management.items():
            if inst == 1 or (inst < 100 and st.servo) or (inst >= 100 and st.running):
                meter.seconds += dt

    def _advance_move(self, dt: float) -> None:
        move = self._move
        assert move is not None
        move.elapsed += dt
        frac = min(1.0, move.elapsed / move.duration)
        pos = [round(a + (b - a) * frac) for a, b in zip(move.start_pulse, move.end_pulse)]
        move.group.set_pulse(pos)
        if frac >= 1.0:
            self._finish(move.group, move.end_pulse, move.end_cartesian)
            self._move = None
            self.sim.state.running = False

    def _advance_job(self, dt: float) -> None:
        """Execute lines while time allows: moves interpolate toward their taught point, CALL JOB
        enters the called job (0x73 then shows it), END returns or follows the cycle (STEP / 1 CYCLE / AUTO)."""
        st = self.sim.state
        task = st.job
        robot = next((g for g in st.groups if g.kind == "R"), None)
        speed = max(task.speed_override, 1) / 10000
        self._line_time += dt * speed
        while st.running:
            prog = self.program(task.job)
            if prog is None:  # the job file went away under us
                st.running = False
                self._calls.clear()
                return
            line = min(task.line, len(prog.lines) - 1)
            target = prog.targets[line]
            length = MOVE_SECONDS if target is not None else OTHER_SECONDS
            if target is not None and robot is not None:
                if self._line_start is None:
                    self._line_start = list(robot.pulse)
                frac = min(1.0, self._line_time / length)
                start = self._line_start
                robot.set_pulse([round(start[i] + ((target[i] if i < len(target) else 0) - start[i]) * frac)
                                 for i in range(8)])
            if self._line_time < length:
                return
            self._line_time -= length
            self._line_start = None
            if line >= len(prog.lines) - 1:  # END
                if self._calls:
                    task.job, task.line = self._calls.pop()
                    task.step = self._step_at(task.job, task.line)
                    continue
                if self.sim.config.demo and st.d:
                    st.d[0] = (st.d[0] + 1) & 0x7FFF_FFFF  # the demo's part counter
                if st.cycle == AUTO:
                    task.line, task.step = 0, 0
                else:
                    st.running = False
                    self._line_time = 0.0
                return
            called = prog.lines[line][len(b"CALL JOB:"):].split()[0] if prog.lines[line].startswith(
                b"CALL JOB:") else None
            callee = self.find_job(called) if called else None
            if callee is not None and len(self._calls) < MAX_CALL_DEPTH:
                self._calls.append((task.job, line + 1))
                task.job, task.line, task.step = callee, 0, 0
                continue
            task.line = line + 1
            task.step = prog.steps[task.line]
            if st.cycle == STEP and target is not None:
                st.running = False
                self._line_time = 0.0
                return
            if st.cycle == ONE_CYCLE and task.line >= len(prog.lines) - 1 and not self._calls:
                st.running = False
                self._line_time = 0.0
                return

    def _step_at(self, job: bytes, line: int) -> int:
        prog = self.program(job)
        return prog.steps[min(line, len(prog.lines) - 1)] if prog else 0

    def _readings(self) -> None:
        """Torque and following error follow motion; a deterministic function of time and position."""
        st = self.sim.state
        moving = st.running
        for g in st.groups:
            for i in range(g.axis_count):
                gravity = (0, -35, 48, 3, 12, 1, 0, 0)[i] if g.kind == "R" else 5
                wobble = math.sin(st.clock * (1.3 + 0.4 * i) + g.pulse[i] / 20000.0)
                g.torque[i] = round(gravity + (18 * wobble if moving else 0)) if st.servo else 0
                g.position_error[i] = round(6 * wobble) if moving and st.servo else 0

    def _demo_alarms(self) -> None:
        """The demo cell: now and then a wire stick stops the job; it is reset and the job restarts."""
        st = self.sim.state
        if self._demo_clear_at is None and st.clock >= self._demo_alarm_at:
            st.raise_alarm(8001, "WIRE STICK", data=1, category=USER_SYSTEM, sub_info="[1]")
            self._demo_clear_at = st.clock + DEMO_ALARM_LENGTH
        elif self._demo_clear_at is not None and st.clock >= self._demo_clear_at:
            st.clear_alarms()
            self._demo_clear_at = None
            self._demo_alarm_at = st.clock + DEMO_ALARM_PERIOD
            if st.mode == "PLAY" and st.servo and not st.running:
                self.start()
