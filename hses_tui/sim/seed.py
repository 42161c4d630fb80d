"""Deterministic initial data: job files, alarm history, variables, I/O, strings (same seed, same cell)."""

from __future__ import annotations

import random

from .hostile import seed_hostile_text
from .names import seed_name_files
from .state import (AUTO, MAJOR, MINOR, OFFLINE, PLAY, USER, USER_SYSTEM, ControllerState, ManagementTime)

CRLF = "\r\n"


def job_file(name: str, moves: int, rng: random.Random, calls: tuple[str, ...] = (), weld: bool = False) -> bytes:
    """A plausible INFORM job (§9.5): /JOB //NAME //POS ///NPOS //INST ///DATE ///ATTR ///GROUP1 NOP .. END."""
    lines = ["/JOB", f"//NAME {name}", "//POS", f"///NPOS {moves},0,0,0,0,0", "///TOOL 0", "///POSTYPE PULSE",
             "///PULSE"]
    for n in range(moves):
        axes = [rng.randint(-40000, 40000) for _ in range(6)]
        lines.append(f"C{n:05d}=" + ",".join(str(a) for a in axes))
    lines += ["//INST", "///DATE 2024/05/14 08:30", "///ATTR SC,RW", "///GROUP1 RB1", "NOP"]
    for call in calls:
        lines.append(f"CALL JOB:{call}")
    for n in range(moves):
        if n % 2 == 0:
            lines.append(f"MOVJ C{n:05d} VJ={rng.choice([10, 25, 50, 80])}.00")
        else:
            lines.append(f"MOVL C{n:05d} V={rng.choice([83.3, 138.0, 250.0])}")
        if weld and n == 1:
            lines.append("ARCON ASF#(1)")
        if weld and n == moves - 2:
            lines.append("ARCOF AEF#(1)")
    if calls or not moves:
        lines.append("TIMER T=0.50")
    lines.append("END")
    return (CRLF.join(lines) + CRLF).encode("ascii")


def _text_file(lines: list[str]) -> bytes:
    return (CRLF.join(lines) + CRLF).encode("ascii")


def seed_files(state: ControllerState, rng: random.Random) -> None:
    files = state.files
    welds = [f"WELD-A{n:02d}" for n in range(1, 6)]
    files.put("MASTER.JBI", job_file("MASTER", 0, rng, calls=("HOME", *welds, "HOME")))
    files.put("HOME.JBI", job_file("HOME", 2, rng))
    files.put("TEST.JBI", job_file("TEST", 4, rng))
    for w in welds:
        files.put(f"{w}.JBI", job_file(w, rng.randint(6, 12), rng, weld=True))
    files.put("PICK-01.JBI", job_file("PICK-01", 5, rng))
    files.put("PALLET1.JBI", job_file("PALLET1", 8, rng))
    files.put("VAR.DAT", _text_file(
        ["//B", "///NUMBER 100", *[f"{i},{v}" for i, v in enumerate(state.b[:10])],
         "//I", "///NUMBER 100", *[f"{i},{v}" for i, v in enumerate(state.i[:10])],
         "//D", "///NUMBER 100", *[f"{i},{v}" for i, v in enumerate(state.d[:10])]]))
    seed_name_files(state)  # IONAME.DAT, EXIONAME.DAT, VARNAME.DAT (FILES.md)
    files.put("TOOL.CND", _text_file(
        ["//TOOL 0", "///NAME TORCH", "0.000,0.000,412.500,0.0000,0.0000,0.0000",
         "///W 2.500", "///XG 0.000,0.000,120.000", "//TOOL 1", "///NAME GRIPPER",
         "0.000,0.000,210.000,0.0000,0.0000,90.0000", "///W 4.200"]))
    params = [f"S1CxG{n:03d}={rng.randint(0, 99999)}" for n in range(60)]
    files.put("ALL.PRM", _text_file(["//PARAM", "///S1CxG", *params, "///RS", "RS000=2", "RS005=1", "RS007=2",
                                     "RS022=1", "RS029=1"]))
    if state.config.hostile_names:
        for name in (b"../x", b"/etc/passwd", b"NUL\x00NAME.JBI", b"BELL\x07\x1b[31mRED.JBI",
                     b"A" * 296 + b".JBI", b"[bold]BOLD[/bold].JBI", b"..\\WIN.JBI"):
            files.put(name, b"/JOB\r\n//NAME X\r\nNOP\r\nEND\r\n")


_ALARMS = [
    (1377, 2, 1, "SERVO POWER SUPPLY ERROR", MAJOR),
    (4107, 8, 3, "OUT OF RANGE (ABSO DATA)", MINOR),
    (4460, 0, 0, "DIVIDE BY ZERO", MINOR),
    (1220, 1, 1, "LAN COMM PARAMETER ERROR", MINOR),
    (8001, 1, 1, "WIRE STICK", USER_SYSTEM),
    (8100, 0, 0, "GAS SHORTAGE", USER),
    (9001, 0, 0, "TORCH CABLE CHECK", USER),
    (100, 0, 0, "OFF-LINE: BATTERY LOW", OFFLINE),
    (20, 0, 0, "CPU COMMUNICATION ERROR", MAJOR),
]


def seed_alarm_history(state: ControllerState, rng: random.Random, entries: int) -> None:
    minute = 0
    for n in range(entries):
        code, data, typ, name, category = _ALARMS[rng.randrange(len(_ALARMS))]
        minute += rng.randint(30, 600)
        t = f"2024/05/{13 - minute // 1440 % 12:02d} {23 - minute // 60 % 24:02d}:{59 - minute % 60:02d}"
        rec = state.raise_alarm(code, name, data=data, type=typ, time=t, category=category, history=False,
                                sub_info="[SV#1]" if code == 1377 else "")
        state.alarms.clear()
        state.history[category].append(rec)  # append: older entries go further back


def seed_state(state: ControllerState) -> None:
    """Fill a fresh state deterministically from the config's seed."""
    cfg = state.config
    rng = random.Random(cfg.seed)
    for idx in range(len(state.b)):
        state.b[idx] = rng.randint(0, 255) if idx < 20 else 0
    for idx in range(len(state.i)):
        state.i[idx] = rng.randint(-1000, 1000) if idx < 20 else 0
    for idx in range(len(state.d)):
        state.d[idx] = rng.randint(-100000, 100000) if idx < 20 else 0
    for idx in range(len(state.r)):
        state.set_variable("R", idx, round(rng.uniform(-100, 100), 2) if idx < 20 else 0.0)
    for idx, text in enumerate(["WELD CELL 1", "SHIFT A", "LOT 2024-05-14", "OPERATOR", "READY"]):
        if idx < len(state.s):
            state.s[idx] = text.encode("ascii")
    if cfg.invalid_text and len(state.s) > 7:
        state.s[6] = b"\x81\x20\xff\xfeBAD\x82"
        state.s[7] = b"OK\x9f\x7fLOT\x83\xff" + b"\xfc\xfc" * 3 + b"\x81"
    for idx in range(min(10, len(state.p))):
        axes = [rng.randint(-50000, 50000) for _ in range(6)] + [0, 0]
        state.p[idx] = (0, 0, 0, 0, 0, *axes) if idx % 2 == 0 else (
            17, 4, 0, 0, 0, 800000 + axes[0], axes[1], 500000 + axes[2], 1800000, 0, axes[5], 0, 0)
    for idx in range(min(2, len(state.bp))):
        state.bp[idx] = (0, rng.randint(0, 300000), 0, 0, 0, 0, 0, 0, 0)
    for idx in range(min(2, len(state.ex))):
        state.ex[idx] = (0, rng.randint(-90000, 90000), rng.randint(-90000, 90000), 0, 0, 0, 0, 0, 0)
    for idx in range(16):
        state.registers[idx] = rng.randint(0, 65535) if idx else 0
    for area in state.profile.io_areas:
        for byte in range(area.first, min(area.last, area.first + 8) + 1):
            state.io[byte] = rng.randint(0, 255) if not area.writable else 0
    # groups: home positions and per-axis readings
    for g in state.groups:
        g.home = [rng.randint(-20000, 20000) if i < g.axis_count else 0 for i in range(8)]
        g.set_pulse(g.home)
        g.figure = 4 if g.kind == "R" else 0
        g.encoder_temperature = [rng.randint(32, 45) if i < g.axis_count else 0 for i in range(8)]
    state.converter_temperature = [rng.randint(38, 50) for _ in state.converter_temperature]
    if state.profile.regen_power:
        state.regen_mask, state.regen_status, state.regen_unit = 0x1, 1, 1
        state.regen_values = [(rng.randint(0, 500), rng.randint(0, 500), rng.randint(10000, 90000)) if n == 0
                              else (0, 0, 0) for n in range(8)]
    seed_system(state)
    seed_alarm_history(state, rng, 40 if cfg.demo else 12)
    if cfg.invalid_text:
        # an active alarm (and its history entry) whose name is not valid Shift-JIS (issue 5)
        state.raise_alarm(1377, b"\x83\x54\xff\x81\x7f\xfc\xfc", data=2, sub_info=b"[\xff\xfe]")
    seed_files(state, rng)
    state.job.job = b"MASTER"
    for t in state.tasks[1:3]:
        t.job = b""
    if cfg.hostile_text:
        seed_hostile_text(state)
    if cfg.demo:
        state.set_mode(PLAY, remote=True)
        state.cycle = AUTO
        state.servo = True
        state.job.job = b"MASTER"  # calls HOME, WELD-A01..A05, HOME: 0x73 shows the called job
        state.job.line = 1
        state.job.step = 0
        state.running = True
        state.speed_limited = False
        if state.d:
            state.d[0] = 1200 + rng.randint(0, 99)  # parts made; counts up with every MASTER cycle


def seed_system(state: ControllerState) -> None:
    prof = state.profile
    ver = prof.software_version.encode()
    robots = [g for g in state.groups if g.kind == "R"]
    for n in range(1, prof.max_robots + 1):
        exists = n <= len(robots)
        state.system_info[10 + n] = (ver, prof.robot_model.encode() if exists else b"",
                                     prof.parameter_version.encode() if exists else b"")
    for n in range(1, prof.max_stations + 1):
        exists = any(g.kind == "S" and g.number == n for g in state.groups)
        state.system_info[20 + n] = (ver, b"", prof.parameter_version.encode() if exists else b"")
    state.system_info[101] = (ver, b"ARC WELDING", prof.parameter_version.encode())
    for n in range(2, 9):
        state.system_info[100 + n] = (ver, b"", b"")
    hours = 12345 * 3600 + 7 * 60 + 32
    starts = b"2019/03/22 08:15"
    state.management[1] = ManagementTime(starts, hours)
    for base, frac in ((10, 0.8), (110, 0.5), (210, 0.3)):
        state.management[base] = ManagementTime(starts, hours * frac)
        for g in state.groups:
            offset = {"R": 0, "B": 0, "S": 10}[g.kind] if g.kind != "B" else None
            if offset is None:
                continue
            state.management[base + offset + g.number] = ManagementTime(starts, hours * frac * 0.99)
    state.management[301] = ManagementTime(starts, hours * 0.2)
