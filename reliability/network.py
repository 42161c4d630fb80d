"""Network faults (issue 5): loss, duplication, reordering, delay spikes, corruption, truncation,
datagrams from another address, answers carrying someone else's request id.

Each scenario runs a fixed, seeded workload of reads and writes through the real client against
the simulator and checks every outcome against the simulator's own state and counters:

- a read is *wrong* when it returns a value different from what the simulator holds (the reads
  touch B000-B099, I000-I059, D000-D059, which nothing changes during the run);
- every write stores a unique value into D060-D099, so ``sim.counters.writes`` proves how many
  times each one was applied (must be at most once; once whenever the client said "ok").

``app_outage`` measures, through the real app under pilot, how long the status bar takes to show
OFFLINE and STALE after the controller goes silent, and how long it takes to recover.
"""

from __future__ import annotations

import asyncio
import random
import time
from collections import Counter
from pathlib import Path
from typing import Any, Awaitable, Callable

from hses_tui.client import HSESClient, OutcomeUnknown, Unreachable
from hses_tui.protocol import AnswerPacket, ControllerError, Division, HSESError, ProtocolError
from hses_tui.sim import Faults, RunningSimulator, SimConfig

from . import late
from .common import LOOPBACK, Row, Scale, app_on, client_for, simulator, wait_until

WRITE_FIRST, WRITE_LAST = 60, 99
READ_LIMIT = {"B": 100, "I": 60, "D": 60}


def seed_values(sim: RunningSimulator) -> None:
    """Distinct, known values in the read area (so a value from the wrong request shows)."""
    st = sim.state
    for i in range(100):
        st.b[i] = (i * 7 + 3) % 256
        st.i[i] = i * 311 - 15000
        st.d[i] = i * 1_000_003 - 50_000_000


def truth(sim: RunningSimulator, var: str, index: int) -> int:
    return {"B": sim.state.b, "I": sim.state.i, "D": sim.state.d}[var][index]


async def workload(sim: RunningSimulator, client: HSESClient, scale: Scale, seed: int = 1,
                   between: Callable[[], Awaitable[None]] | None = None) -> dict[str, Any]:
    """Seeded reads (single and plural) interleaved with unique writes; returns the figures."""
    rng = random.Random(seed)
    f: Counter[str] = Counter()
    written: list[tuple[int, int, str]] = []  # (index, value, outcome)
    plan = ["read"] * scale.reads + ["write"] * scale.writes
    rng.shuffle(plan)
    n_write = 0
    for step in plan:
        if between is not None:
            await between()
        if step == "read":
            var = rng.choice("BID")
            plural = rng.random() < 0.3
            start = rng.randrange(READ_LIMIT[var] - (10 if plural else 0))
            f["reads"] += 1
            try:
                if plural:
                    got = await client.read_range(var, start, 10)
                    want = [truth(sim, var, start + k) for k in range(10)]
                else:
                    got = await client.read_variable(var, start)
                    want = truth(sim, var, start)
            except Unreachable:
                f["reads unreachable"] += 1
                continue
            except (ControllerError, ProtocolError):
                f["reads refused/garbled"] += 1  # shown as an error, never as a value
                continue
            f["reads completed"] += 1
            if got != want:
                f["wrong values"] += 1
        else:
            index = WRITE_FIRST + n_write % (WRITE_LAST - WRITE_FIRST + 1)
            value = 700_000_000 + n_write
            n_write += 1
            f["writes"] += 1
            try:
                await client.write_variable("D", index, value)
                outcome = "ok"
            except OutcomeUnknown:
                outcome = "unknown"
            except Unreachable:
                outcome = "not sent"
            except (ControllerError, ProtocolError):
                outcome = "refused"
            written.append((index, value, outcome))
            f[f"writes {outcome}"] += 1
    applied = Counter(v for addr, v in sim.counters.writes if str(addr).startswith("D"))
    for index, value, outcome in written:
        times = applied.get(value, 0)
        if times > 1:
            f["writes applied more than once"] += 1
        if outcome == "ok" and times != 1:
            f["ok but not applied"] += 1
        if outcome in ("refused", "not sent") and times:
            f["said not done, but applied"] += 1
        if outcome == "unknown" and times:
            f["unknown (applied)"] += 1
    f["outcome unknown reported"] = f["writes unknown"]
    st = client.stats
    f["retries"] = st.retries
    f["discarded late"] = st.discarded_late
    f["discarded duplicate"] = st.discarded_duplicate
    f["discarded foreign"] = st.discarded_foreign
    f["discarded malformed"] = st.discarded_malformed
    return dict(f)


def verdict(f: dict[str, Any]) -> bool:
    """The safety rules: no wrong value, no write twice, no false "done" / "not done"."""
    return (f.get("wrong values", 0) == 0 and f.get("writes applied more than once", 0) == 0
            and f.get("ok but not applied", 0) == 0 and f.get("said not done, but applied", 0) == 0)


def summary(f: dict[str, Any]) -> str:
    parts = [f"reads {f.get('reads completed', 0)}/{f.get('reads', 0)} completed",
             f"wrong values {f.get('wrong values', 0)}",
             f"writes ok {f.get('writes ok', 0)}/{f.get('writes', 0)}",
             f"applied >1: {f.get('writes applied more than once', 0)}",
             f"outcome unknown {f.get('outcome unknown reported', 0)}"
             f" (applied {f.get('unknown (applied)', 0)})"]
    if f.get("said not done, but applied"):
        parts.append(f"reported refused but applied {f['said not done, but applied']} "
                     f"(status 0x00->0x08 flips {f.get('status 0x00->0x08 flips', 0)})")
    if f.get("reads refused/garbled"):
        parts.append(f"shown as error {f['reads refused/garbled']}")
    discards = {k: f.get(k, 0) for k in ("discarded late", "discarded duplicate", "discarded foreign",
                                          "discarded malformed") if f.get(k, 0)}
    if discards:
        parts.append("discarded " + "/".join(f"{k.split()[1]} {v}" for k, v in discards.items()))
    if f.get("status never shown (10 s)"):
        parts.append("APP: status never shown within 10 s")
    if "t_first_status" in f:
        parts.append(f"app: first status {f['t_first_status']:.2f} s")
    if "t_offline" in f:
        parts.append(f"OFFLINE shown {f['t_offline']:.2f} s, STALE {f['t_stale']:.2f} s,"
                     f" recovered {f['t_recover']:.2f} s")
    return "; ".join(parts)


# ---------------------------------------------------------------------- hostile senders
class Spoofer:
    """Before every operation, sends a burst of well-formed answers with wrong data to the client's
    robot socket: one for every request id. ``from_sim``: from the controller's own address, with
    only ids the client is not about to use (someone else's / stale ids); else from another port.
    The burst is queued in the client's socket ahead of the real answer, so it is read first."""

    WINDOW = 8  # ids the client may allocate for the next operation (a plural read may take several)

    def __init__(self, sim: RunningSimulator, client: HSESClient, from_sim: bool) -> None:
        self.sim, self.client, self.from_sim = sim, client, from_sim
        self.sent = 0
        self._transport: Any = None

    @staticmethod
    def _answers(rid: int) -> list[bytes]:
        wrong = [b"\xff" * 4, b"\x01\x00\x00\x00" * 10, b"\x7f" * 40]
        return [AnswerPacket(Division.ROBOT, rid, svc, 0, (), data).encode()
                for svc in (0x8E, 0x81, 0xB3) for data in wrong]

    async def between(self) -> None:
        channel = self.client._robot
        assert channel is not None and not channel.closed
        target = channel.current.sockname[:2]
        if self.from_sim:
            transport = self.sim.robot.transport  # the controller's own socket and address
        else:
            if self._transport is None:
                loop = asyncio.get_running_loop()
                self._transport, _ = await loop.create_datagram_endpoint(asyncio.DatagramProtocol,
                                                                         local_addr=(LOOPBACK, 0))
            transport = self._transport
        port = channel.current  # the local port the next requests go out from
        upcoming = set(port.book.upcoming(self.WINDOW))
        for rid in range(1, 256):
            if self.from_sim and (rid in port.in_flight or rid in upcoming):
                continue  # only ids that are not ours
            answers = self._answers(rid)
            transport.sendto(answers[(rid + self.sent) % len(answers)], target)
            self.sent += 1

    async def stop(self) -> None:
        if self._transport is not None:
            self._transport.close()


class DelaySpikes:
    """Of every 6 operations, the answers to 2 are delayed by ``spike_ms`` (longer than the timeout):
    their late answers arrive while later requests are in flight."""

    def __init__(self, faults: Faults, spike_ms: float) -> None:
        self.faults, self.spike_ms = faults, spike_ms
        self.ops = 0
        self.spikes = 0

    async def between(self) -> None:
        self.ops += 1
        spike = self.ops % 6 < 2
        self.spikes += spike
        self.faults.delay_ms = self.spike_ms if spike else 0.0


class Corrupter:
    """Flips one bit in a fraction of the answers, only in the header (bytes 0-31) or only in the
    data part, so the two cases can be told apart (Faults.corrupt picks any byte)."""

    def __init__(self, sim: RunningSimulator, probability: float, where: str, seed: int) -> None:
        self.sim, self.probability, self.where = sim, probability, where
        self.rng = random.Random(seed)
        self.flipped = 0
        self.status_to_08 = 0  # 0x00 -> 0x08 is a defined status ("command not defined"): undetectable
        original = sim._sendto

        def sendto(port: Any, answer: bytes, addr: Any) -> None:
            lo, hi = (0, 32) if where == "header" else (32, len(answer))
            if hi > lo and self.rng.random() < self.probability:
                pos = self.rng.randrange(lo, hi)
                bit = 1 << self.rng.randrange(8)
                if pos == 25 and answer[25] == 0 and bit == 0x08:
                    self.status_to_08 += 1
                answer = answer[:pos] + bytes([answer[pos] ^ bit]) + answer[pos + 1:]
                self.flipped += 1
            original(port, answer, addr)

        sim._sendto = sendto  # type: ignore[method-assign]


# ---------------------------------------------------------------------- the scenarios
NETWORK_FAULTS: dict[str, tuple[str, dict[str, Any]]] = {
    "loss 0 %": ("no fault (baseline)", dict()),
    "loss 10 %": ("10 % of requests and answers dropped", dict(loss=0.10)),
    "loss 30 %": ("30 % of requests and answers dropped", dict(loss=0.30)),
    "loss 60 %": ("60 % of requests and answers dropped", dict(loss=0.60)),
    "duplication": ("30 % of answers sent twice", dict(duplicate=0.30)),
    "reordering": ("30 % of answers held back behind the next one", dict(reorder=0.30)),
    "delay spikes": ("answers delayed 250 ms (timeout 100 ms) a third of the time", dict()),
    "corruption (header)": ("20 % of answers: one bit flipped in the 32-byte header", dict()),
    "corruption (data)": ("20 % of answers: one bit flipped in the data part", dict()),
    "truncation": ("20 % of answers cut short", dict(truncate=0.20)),
    "foreign address": ("forged answers, every request id, from another port", dict()),
    "foreign request id": ("forged answers from the controller's address, ids not in flight", dict()),
    # reliability/late.py: copies of answers 0.1-10 s late (issue 9 item 1); no app timing
    "late duplicate answers (robot port)": ("30 % of robot-port answers repeated 0.1-10 s late", dict()),
    "late duplicate answers (file port)": ("30 % of file-port answers repeated 0.1-10 s late", dict()),
}


async def network_row(name: str, scale: Scale, folder: Path | None = None, seed: int = 7) -> Row:
    """Run one network fault through the client (and, with ``folder``, through the app)."""
    if name in late.LATE_ROWS:
        port = "robot" if "robot" in name else "file"
        # the file port: a fifth as many transfers (each is a few round trips)
        return await late.late_row(port, scale.late_reads if port == "robot" else scale.late_reads // 5,
                                   seed)
    done, params = NETWORK_FAULTS[name]
    faults = Faults(seed=seed, **params)
    async with simulator(SimConfig(motion=False), faults) as sim:
        seed_values(sim)
        client = client_for(sim, writes=True)
        async with client:
            helper: Any = None
            between = None
            if name == "delay spikes":
                helper = DelaySpikes(faults, spike_ms=250.0)
                between = helper.between
            elif name.startswith("corruption"):
                helper = Corrupter(sim, 0.20, "header" if "header" in name else "data", seed)
            elif name.startswith("foreign"):
                helper = Spoofer(sim, client, from_sim=name == "foreign request id")
                between = helper.between
            try:
                figures = await workload(sim, client, scale, seed=seed, between=between)
            finally:
                if isinstance(helper, Spoofer):
                    await helper.stop()
                    figures_sent = helper.sent
                faults.delay_ms = 0.0
            if isinstance(helper, Spoofer):
                figures["forged answers sent"] = figures_sent
            if isinstance(helper, Corrupter):
                figures["bits flipped"] = helper.flipped
                figures["status 0x00->0x08 flips"] = helper.status_to_08
                helper.probability = 0.0
        if folder is not None:
            figures.update(await app_outage(sim, folder / name.replace(" ", "_").replace("%", "pct"), scale))
    figures["fault stats"] = dict(faults.stats)
    ok: bool | str = verdict(figures)
    if name == "corruption (data)":
        # HSES has no checksum of its own: a flipped bit inside a value is a well-formed answer
        # that no client can detect. On a real link UDP's checksum drops it before the client;
        # the simulator flips after the kernel checksummed. A protocol limit, reported as such.
        ok = "LIMIT" if verdict(dict(figures, **{"wrong values": 0})) else False
    if name == "corruption (header)" and not ok and verdict(dict(figures, **{"said not done, but applied": 0})) \
            and figures.get("said not done, but applied", 0) <= figures.get("status 0x00->0x08 flips", 0):
        # Status 0x08 is a defined refusal: a 0x00 -> 0x08 flip is a well-formed error answer.
        ok = "LIMIT"
    if name.startswith("foreign") and figures.get("discarded foreign", 0) + figures.get("discarded late", 0) \
            + figures.get("discarded duplicate", 0) == 0:
        ok = False  # the attack never reached the client: the row proves nothing
    if folder is not None and not figures.get("app ok", False):
        ok = False
    return Row(name, done, summary(figures), ok, figures)


async def app_outage(sim: RunningSimulator, folder: Path, scale: Scale) -> dict[str, Any]:
    """Through the app: run under the current faults, then silence, then recovery; times in s."""
    from hses_tui.tui.messages import LinkChanged

    out: dict[str, Any] = {}
    folder.mkdir(parents=True, exist_ok=True)
    async with app_on(sim, folder, wait_status=False) as run:
        t_start = time.monotonic()
        try:
            await run.until(lambda: run.app.status is not None and ("PLAY" in run.bar() or "TEACH" in run.bar()),
                            10.0)
        except AssertionError:
            out["status never shown (10 s)"] = True
            out["app ok"] = False
            out["poll problem"] = run.app.bar.state.problem
            return out
        out["t_first_status"] = time.monotonic() - t_start
        # Let the app poll under the fault for a while: how often does it flap to OFFLINE?
        start = time.monotonic()
        await wait_until(lambda: time.monotonic() - start >= scale.app_seconds, scale.app_seconds + 5)
        changes = [m.state for m in run.messages if isinstance(m, LinkChanged)]
        out["false OFFLINE while answering"] = changes.count("OFFLINE")
        sim.silent = True
        t0 = time.monotonic()
        await run.until(lambda: "OFFLINE" in run.bar(), 10.0, "OFFLINE never shown")
        out["t_offline"] = time.monotonic() - t0
        await run.until(lambda: "STALE" in run.bar(), 10.0, "STALE never shown")
        out["t_stale"] = time.monotonic() - t0
        sim.silent = False
        t1 = time.monotonic()
        # Recovered: answers again (ONLINE, or TIMING OUT while a lossy link still drops some:
        # client/link.py's hysteresis) and the status is fresh. The bar's STALE follows the oldest
        # visible panel, which under heavy loss (60 %) may honestly stay stale: not a failure.
        # (The app's clock is time.monotonic here.)
        await run.until(lambda: ("ONLINE" in run.bar() or "TIMING OUT" in run.bar())
                        and (run.app.session.reading("status").at or 0.0) >= t1, 20.0, "never recovered")
        out["t_recover"] = time.monotonic() - t1
        out["app ok"] = True
    return out


async def network_rows(scale: Scale, folder: Path | None, names: list[str] | None = None) -> list[Row]:
    rows = []
    for name in names or list(NETWORK_FAULTS):
        try:
            rows.append(await network_row(name, scale, folder))
        except (AssertionError, HSESError, OSError) as exc:
            rows.append(Row(name, NETWORK_FAULTS[name][0], f"scenario failed: {exc}", False))
    return rows
