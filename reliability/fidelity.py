"""Controller answers that are legal but unusual (issue 9 item 3): an undocumented status byte (on
the robot port and on the file port), and position / torque answers shorter than the usual 52 / 32
bytes. Client and app together."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from hses_tui.client import OutcomeUnknown, TransferError, Unreachable
from hses_tui.protocol import ControllerError, Division, ProtocolError
from hses_tui.sim import SimConfig

from .common import Row, Scale, app_on, client_for, simulator

UNKNOWN_STATUS = 0x42


def answer_with_status(sim: Any, status: int) -> None:
    """Every robot-port answer leaves with ``status`` in byte 25; the request is executed as usual
    (a controller of a firmware §3.1 does not describe, or a damaged byte)."""
    original = sim._sendto

    def send(port: Any, answer: bytes, addr: Any) -> None:
        if port.division == Division.ROBOT:
            answer = answer[:25] + bytes([status]) + answer[26:]
        original(port, answer, addr)

    sim._sendto = send


async def unknown_status(folder: Path, scale: Scale) -> Row:
    done = (f"every robot-port answer carries status 0x{UNKNOWN_STATUS:02X} (not in §3.1); "
            f"{scale.reads} reads, {scale.writes} writes, and the app")
    f: dict[str, Any] = {}
    async with simulator(SimConfig(motion=False)) as sim:
        async with app_on(sim, folder) as run:
            answer_with_status(sim, UNKNOWN_STATUS)
            t0 = time.monotonic()
            await run.until(lambda: "STALE" in run.bar(), 10.0, "data never marked STALE")
            f["t_stale"] = time.monotonic() - t0
        async with client_for(sim, writes=True) as client:
            named = silent = other = 0
            for _ in range(scale.reads):
                try:
                    await client.read_variable("D", 1)
                    other += 1  # a value from an answer that is not a normal one
                except Unreachable:
                    silent += 1
                except ProtocolError as exc:
                    named += f"0x{UNKNOWN_STATUS:02X}" in str(exc)
            f["reads: protocol error naming the byte"] = named
            f["reads: no answer"] = silent
            f["reads: returned a value"] = other
            unknown = 0
            for k in range(scale.writes):
                try:
                    await client.write_variable("D", 80, 5000 + k)
                except OutcomeUnknown as exc:
                    unknown += f"unknown status 0x{UNKNOWN_STATUS:02X}: outcome unknown" in str(exc)
            f["writes: outcome unknown naming the byte"] = unknown
            f["timeouts"] = client.stats.timeouts
        applied = [w for w in sim.counters.writes if w[0] == "D080"]
        f["writes applied"] = len(applied)
        f["writes applied more than once"] = len(applied) - len(set(applied))
    ok = (f["reads: protocol error naming the byte"] == scale.reads and f["reads: no answer"] == 0
          and f["writes: outcome unknown naming the byte"] == scale.writes
          and f["writes applied"] == scale.writes and f["writes applied more than once"] == 0
          and f["timeouts"] == 0)
    return Row("unknown status byte", done,
               f"reads: {f['reads: protocol error naming the byte']}/{scale.reads} a protocol error "
               f"naming 0x{UNKNOWN_STATUS:02X}, {f['reads: no answer']} 'no answer'; writes: "
               f"{f['writes: outcome unknown naming the byte']}/{scale.writes} 'outcome unknown' naming "
               f"it, applied {f['writes applied']} (more than once: {f['writes applied more than once']}); "
               f"timeouts {f['timeouts']}; app STALE after {f['t_stale']:.2f} s", ok, f)


JOB = b"/JOB\r\n//NAME BIG\r\n" + b"MOVJ VJ=10.00\r\n" * 90 + b"NOP\r\nEND\r\n"  # 3 blocks


async def unknown_file_status(folder: Path, scale: Scale) -> Row:
    """The file port's normal answers carry an undefined status (SimConfig file_answer_status):
    every answer, or only the one that ends an operation (a load's last ACK, a save's last block)."""
    n = max(scale.writes, 4)
    done = (f"file-port answers carry status 0x{UNKNOWN_STATUS:02X} (every answer, or only the last of "
            f"each operation); {n} deletes, {n} + {n} uploads of a 3-block job, {n} + {n} downloads "
            f"and lists, and the app's session")
    byte = f"unknown status 0x{UNKNOWN_STATUS:02X}"
    f: dict[str, Any] = {"said no answer": 0, "said refused": 0, "other outcome": 0, "timeouts": 0}
    local = folder / "unknown_file_status"
    local.mkdir(parents=True, exist_ok=True)
    source = local / "BIG.JBI"
    source.write_bytes(JOB)
    blocks = -(-len(JOB) // 479)

    def heard(kind: str, exc: BaseException, expected: type, unknown: bool) -> None:
        text = str(exc)
        if "no answer" in text or "never confirmed" in text:
            f["said no answer"] += 1
        elif isinstance(exc, ControllerError):
            f["said refused"] += 1
        elif isinstance(exc, expected) and byte in text and (not unknown or "outcome unknown" in text):
            f[kind] = f.get(kind, 0) + 1
        else:
            f["other outcome"] += 1

    for on in ("every", "last"):
        config = SimConfig(motion=False, file_answer_status=UNKNOWN_STATUS, file_answer_status_on=on,
                           load_needs_teach=False)
        async with simulator(config) as sim:
            async with client_for(sim, writes=True) as client:
                for k in range(n):
                    name = f"J{k:03d}.JBI"
                    sim.state.files.put(name, JOB)
                    before = sim.counters.received
                    if on == "every":
                        try:
                            await client.delete(name)
                            f["other outcome"] += 1
                        except Exception as exc:  # noqa: BLE001 (each kind counted)
                            heard("deletes: outcome unknown naming the byte", exc, OutcomeUnknown, True)
                        f["deletes applied"] = f.get("deletes applied", 0) + (name not in sim.state.files)
                        f["requests resent"] = f.get("requests resent", 0) + (sim.counters.received - before - 1)
                        sim.state.files.put(name, JOB)
                    before = sim.counters.received
                    try:
                        await client.upload(source, f"U{k:03d}.JBI", None)
                        f["other outcome"] += 1
                    except Exception as exc:  # noqa: BLE001
                        heard(f"uploads ({on}): outcome unknown naming the byte", exc, TransferError, True)
                    sent = 1 if on == "every" else 1 + blocks
                    f["requests resent"] = f.get("requests resent", 0) + (sim.counters.received - before - sent)
                    f[f"uploads ({on}): stored"] = f.get(f"uploads ({on}): stored", 0) + (
                        sim.state.files.get(f"U{k:03d}.JBI") == JOB)
                    for what, call in (("downloads", lambda: client.download(name, local, None, overwrite=False)),
                                       ("lists", lambda: client.list_files("*.JBI"))):
                        try:
                            await call()
                            f["other outcome"] += 1
                        except Exception as exc:  # noqa: BLE001
                            heard(f"{what} ({on}): a protocol error naming the byte", exc, ProtocolError, False)
                f["timeouts"] += client.stats.timeouts
                if on == "every":  # the app's operator actions (the Files screen calls these)
                    from hses_tui.session import ControllerSession

                    session = ControllerSession("cell", client)
                    sim.state.files.put("APP.JBI", JOB)
                    outcomes = [await session.actions.delete("APP.JBI"),
                                await session.actions.upload(source, "APP2.JBI")]
                    f["app: outcome unknown naming the byte"] = sum(
                        o.unknown and not o.done and byte in o.text for o in outcomes)
    f["files left on disk"] = len([p for p in local.iterdir() if p != source])
    expected = {"deletes: outcome unknown naming the byte": n, "deletes applied": n,
                "uploads (every): outcome unknown naming the byte": n, "uploads (every): stored": 0,
                "uploads (last): outcome unknown naming the byte": n, "uploads (last): stored": n,
                "downloads (every): a protocol error naming the byte": n,
                "downloads (last): a protocol error naming the byte": n,
                "lists (every): a protocol error naming the byte": n,
                "lists (last): a protocol error naming the byte": n,
                "app: outcome unknown naming the byte": 2, "requests resent": 0, "files left on disk": 0,
                "said no answer": 0, "said refused": 0, "other outcome": 0, "timeouts": 0}
    ok = all(f.get(key, 0) == value for key, value in expected.items())
    g = f.get
    return Row("unknown status byte (file port)", done,
               f"deletes: {g('deletes: outcome unknown naming the byte', 0)}/{n} 'outcome unknown' naming "
               f"0x{UNKNOWN_STATUS:02X}, applied {g('deletes applied', 0)}; uploads: every answer "
               f"{g('uploads (every): outcome unknown naming the byte', 0)}/{n} and last ACK "
               f"{g('uploads (last): outcome unknown naming the byte', 0)}/{n} 'outcome unknown' (stored "
               f"{g('uploads (every): stored', 0)} and {g('uploads (last): stored', 0)}); downloads "
               f"{g('downloads (every): a protocol error naming the byte', 0)}+"
               f"{g('downloads (last): a protocol error naming the byte', 0)}/{2 * n} and lists "
               f"{g('lists (every): a protocol error naming the byte', 0)}+"
               f"{g('lists (last): a protocol error naming the byte', 0)}/{2 * n} a protocol error naming "
               f"it; 'no answer' {f['said no answer']}, 'refused' {f['said refused']}, requests resent "
               f"{g('requests resent', 0)}, files left {f['files left on disk']}, timeouts {f['timeouts']}; "
               f"app session {g('app: outcome unknown naming the byte', 0)}/2 'outcome unknown'", ok, f)


async def short_answers(folder: Path, scale: Scale) -> Row:
    done = f"position answers of 44 bytes, torque of 24 (§4.2, §5.8); {scale.reads} reads of each"
    f: dict[str, Any] = {"wrong values": 0, "absent axes shown as a number": 0}
    config = SimConfig(motion=False, position_answer_size=44, torque_answer_size=24)
    async with simulator(config) as sim:
        r1 = sim.state.group("R1")
        async with client_for(sim) as client:
            for k in range(scale.reads):
                r1.set_pulse([k, -k, 2 * k, -2 * k, 3 * k, -3 * k])
                r1.torque[:6] = [k % 100, -(k % 100), 1, 2, 3, 4]
                pulse = await client.read_position("R1")
                torque = await client.read_torque("R1")
                sent = (tuple(r1.pulse[:6]), tuple(r1.torque[:6]))
                f["wrong values"] += (pulse.axes[:6], torque.values[:6]) != sent
                f["absent axes shown as a number"] += sum(
                    v is not None for v in (pulse.axis(6), pulse.axis(7), torque.axis(6), torque.axis(7)))
        r1.torque[:6] = [61, -62, 63, -64, 65, -66]
        async with app_on(sim, folder) as run:
            await run.until(lambda: all(str(t) in run.text() for t in (61, -62, 63, -64, 65, -66)), 10.0,
                            "the dashboard never showed the short torque answer")
            f["app shows the six torques"] = True
    ok = f["wrong values"] == 0 and f["absent axes shown as a number"] == 0 and f["app shows the six torques"]
    return Row("short answers", done,
               f"wrong values {f['wrong values']}; axes 7/8 reported as not sent, never 0 "
               f"({f['absent axes shown as a number']} shown as a number); the dashboard shows the six "
               "torques", ok, f)


SCENARIOS = [unknown_status, unknown_file_status, short_answers]
