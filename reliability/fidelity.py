"""Controller answers that are legal but unusual (issue 9 item 3): an undocumented status byte, and
position / torque answers shorter than the usual 52 / 32 bytes. Client and app together."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from hses_tui.client import OutcomeUnknown, Unreachable
from hses_tui.protocol import Division, ProtocolError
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


SCENARIOS = [unknown_status, short_answers]
