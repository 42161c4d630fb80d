"""Fuzzing the datagram decoders, the answer decoders of every read, the file-list parser and the
simulator's request handlers (issue 5).

Rules checked for every input:
- codec: ``decode_answer`` / ``decode_request`` / ``Operation.result`` / ``parse_file_list`` raise
  nothing but the typed errors (ProtocolError; ControllerError for an error status);
- simulator: ``handle_robot`` / ``handle_file`` never raise and never reach their "a bug must
  not take the controller down" fallback (logged, answered 0xCFFF); every answer is a valid
  HSES answer with the request's id, ACK 1, service | 0x80, a §3.1 status, no data when it is an
  error; a datagram shorter than 32 bytes gets no answer;
- no input takes longer than ``HANG_S`` (a SIGALRM timer turns a hang into a reported failure).

Inputs: random bytes, mutations of valid requests and answers (bit flips, byte sets, cuts,
extensions, splices, header-field rewrites) and structurally valid headers with random command,
instance, attribute, service and data. Seeded: a run repeats exactly.
"""

from __future__ import annotations

import logging
import random
import signal
import struct
import time
import traceback
from dataclasses import dataclass, field
from typing import Any, Callable

from hses_tui import protocol as P
from hses_tui.protocol import (AnswerPacket, ControllerError, Division, ProtocolError, RequestPacket,
                               decode_answer, decode_request, parse_file_list)
from hses_tui.protocol.framing import ANSWER_STATUSES

HANG_S = 2.0


class Hang(Exception):
    pass


def _alarm(signum: int, frame: Any) -> None:
    raise Hang()


# ---------------------------------------------------------------------- seeds
def read_operations() -> list[Any]:
    """One operation per answer decoder the client uses."""
    V = P.VarType
    ops = [P.read_status(), P.read_alarm(1), P.read_alarm_history(P.AlarmCategory(0), 1), P.read_alarm_detail(1),
           P.read_job(0), P.read_axis_config("R1"), P.read_position("R1"), P.read_position("R1", True),
           P.read_torque("R1"), P.read_position_error("R1"), P.read_management_time(1), P.read_system_info(11),
           P.read_encoder_temperature("R1"), P.read_regen_power(), P.read_converter_temperature(1)]
    for var in (V.B, V.I, V.D, V.R, V.S, V.P, V.BP, V.EX, V.M, V.IO):
        index = 1001 if var is V.IO else 1
        ops.append(P.read_variable(var, index))
        ops.append(P.read_variable(var, index, s_width=32) if var is V.S else P.read_plural(var, index, 2))
    return ops


def seed_requests() -> list[bytes]:
    """Valid request datagrams: every read, some writes and control commands, file requests."""
    V = P.VarType
    ops = read_operations() + [
        P.write_variable(V.B, 5, 7), P.write_variable(V.D, 3, -5), P.write_variable(V.R, 2, 1.5),
        P.write_variable(V.S, 1, P.Text.of("ABC")), P.write_plural(V.I, 0, [1, 2, 3]), P.set_servo(True),
        P.set_hold(False), P.set_cycle(P.Cycle.AUTO), P.alarm_reset(), P.select_job("TEST"), P.start_job(),
        P.show_message("HELLO")]
    out = [op.request(i % 255 + 1).encode() for i, op in enumerate(ops)]
    for service, name in ((P.Service.FILE_LIST, b"*.JBI"), (P.Service.FILE_SAVE, b"MASTER.JBI"),
                          (P.Service.FILE_LOAD, b"NEW.JBI"), (P.Service.FILE_DELETE, b"TEST.JBI")):
        out.append(P.file_request(service, 9, name))
        out.append(P.file_ack(service, 9, 1))
        out.append(P.file_data(service, 9, 1, b"/JOB\r\nNOP\r\nEND\r\n", True))
    return [bytes(x if isinstance(x, (bytes, bytearray)) else x.encode()) for x in out]


def seed_answers() -> list[bytes]:
    from hses_tui.sim import SimConfig, Simulator

    sim = Simulator(SimConfig(motion=False, invalid_text=True, hostile_names=True))
    out: list[bytes] = []
    for datagram in seed_requests():
        handler = sim.handle_file if datagram[9] == Division.FILE else sim.handle_robot
        out.extend(handler(datagram))
    return out


# ---------------------------------------------------------------------- generators
COMMANDS = [0x70, 0x71, 0x72, 0x73, 0x74, 0x75, 0x76, 0x77, 0x78, 0x79, 0x7A, 0x7B, 0x7C, 0x7D, 0x7E, 0x7F,
            0x80, 0x81, 0x82, 0x83, 0x84, 0x85, 0x86, 0x87, 0x88, 0x89, 0x8A, 0x8B, 0x8C, *range(0x300, 0x30D),
            0x411, 0x412, 0x413]
SERVICES = [0x01, 0x02, 0x0E, 0x10, 0x33, 0x34, 0x09, 0x15, 0x16, 0x32]
_HDR = struct.Struct("<4sHHBBBBI8s")


class Generator:
    """Seeded inputs: 25 % random bytes, 40 % mutated seeds, 35 % structured requests."""

    def __init__(self, seed: int, seeds: list[bytes]) -> None:
        self.rng = random.Random(seed)
        self.seeds = seeds

    def random_bytes(self) -> bytes:
        r = self.rng
        n = r.choice((r.randrange(0, 40), r.randrange(0, 600), 32, 31, 33))
        return r.randbytes(n)

    def mutate(self, data: bytes) -> bytes:
        r = self.rng
        buf = bytearray(data)
        for _ in range(r.randint(1, 4)):
            op = r.randrange(7)
            if op == 0 and buf:
                i = r.randrange(len(buf))
                buf[i] ^= 1 << r.randrange(8)
            elif op == 1 and buf:
                buf[r.randrange(len(buf))] = r.choice((0, 0xFF, 0x7F, 0x80, 0x20, r.randrange(256)))
            elif op == 2:
                del buf[r.randrange(len(buf) + 1):]
            elif op == 3:
                buf.extend(r.randbytes(r.randrange(1, 64)))
            elif op == 4:
                other = r.choice(self.seeds)
                cut = r.randrange(len(other) + 1)
                buf = buf[:cut] + bytearray(other[cut:])
            elif op == 5 and len(buf) >= 8:
                struct.pack_into("<H", buf, 6, max(0, len(buf) - 32) if r.random() < 0.7 else r.randrange(65536))
            elif op == 6 and len(buf) >= 32:
                off = r.choice((24, 26, 28, 29, 30, 12, 10, 11, 9))
                buf[off] = r.randrange(256)
        return bytes(buf)

    def structured(self) -> bytes:
        r = self.rng
        division = 1 if r.random() < 0.8 else 2
        command = r.choice(COMMANDS) if r.random() < 0.9 else r.randrange(65536)
        instance = r.choice((0, 1, 2, 3, 4, 5, 10, 11, 99, 100, 101, 127, 128, 999, 1000, 1001, 2000, 2500,
                             3000, 4000, 4096, 65535, r.randrange(65536)))
        attribute = r.choice((0, 1, 2, 3, 5, 8, 26, 255, r.randrange(256)))
        service = r.choice(SERVICES) if r.random() < 0.9 else r.randrange(256)
        n = r.choice((0, 0, 1, 2, 4, 8, 16, 32, 52, r.randrange(0, 480)))
        data = r.randbytes(n)
        if division == 2:
            command = instance = attribute = 0
            if r.random() < 0.5:
                data = r.choice((b"*.JBI", b"*", b"MASTER.JBI", b"NEW.JBI", b"../x", b"", b"A" * 300))[:479]
        ack = 0 if r.random() < 0.85 else 1
        block = 0 if r.random() < 0.8 else r.choice((1, 2, 0x80000001, 0x80000000, r.randrange(2**32)))
        return RequestPacket(division, r.randrange(256), command, instance, attribute, service, data, ack,
                             block).encode()

    def next(self) -> bytes:
        x = self.rng.random()
        if x < 0.25:
            return self.random_bytes()
        if x < 0.65:
            return self.mutate(self.rng.choice(self.seeds))
        return self.structured()


# ---------------------------------------------------------------------- targets
@dataclass
class Report:
    """What one fuzz run found."""

    target: str
    inputs: int = 0
    typed_errors: int = 0
    failures: int = 0
    hangs: int = 0
    answers: int = 0
    seconds: float = 0.0
    examples: list[str] = field(default_factory=list)

    def fail(self, datagram: bytes, what: str) -> None:
        self.failures += 1
        if len(self.examples) < 5:
            self.examples.append(f"{datagram.hex()} -> {what}")

    def merge(self, other: "Report") -> None:
        for name in ("inputs", "typed_errors", "failures", "hangs", "answers"):
            setattr(self, name, getattr(self, name) + getattr(other, name))
        self.seconds = max(self.seconds, other.seconds)
        self.examples.extend(other.examples[: 5 - len(self.examples)])


_OPS = None


def check_codec(datagram: bytes, report: Report, rng: random.Random) -> None:
    """The decoders on one input: only typed errors."""
    global _OPS
    if _OPS is None:
        _OPS = read_operations()
    for decode in (decode_answer, decode_request):
        try:
            decode(datagram)
        except ProtocolError:
            report.typed_errors += 1
        except Exception as exc:
            report.fail(datagram, f"{decode.__name__}: {type(exc).__name__}: {exc}")
    # The bytes after the header as the data part of an answer to each read (status 0 or an error).
    data = datagram[32:511] if len(datagram) > 32 else datagram[:479]
    op = _OPS[rng.randrange(len(_OPS))]
    status, added = (0, ()) if rng.random() < 0.85 else rng.choice(((0x1F, (0xA001,)), (0x08, ()), (0x1F, (rng.randrange(65536),))))
    try:
        op.result(AnswerPacket(Division.ROBOT, 1, op.service | 0x80, status, added, data))
    except (ProtocolError, ControllerError):
        report.typed_errors += 1
    except Exception as exc:
        report.fail(data, f"{op.label}.result: {type(exc).__name__}: {exc}")
    try:
        names = parse_file_list(data, "cp932")
        for name in names:
            try:
                P.check_file_name(name)
            except P.InvalidRequest:
                pass
    except ProtocolError:
        report.typed_errors += 1
    except Exception as exc:
        report.fail(data, f"parse_file_list: {type(exc).__name__}: {exc}")


class _Fallback(logging.Handler):
    """Counts the simulator's "a bug must not take the controller down" log records."""

    def __init__(self) -> None:
        super().__init__(logging.ERROR)
        self.records: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        text = record.getMessage()
        if record.exc_info:
            text += " | " + "".join(traceback.format_exception(*record.exc_info)[-2:]).strip()
        self.records.append(text)


def check_answers(datagram: bytes, answers: list[bytes], division: int, report: Report) -> None:
    """Every answer is one a controller could send for this datagram."""
    if len(datagram) < 32:
        if answers:
            report.fail(datagram, "answered a datagram shorter than the header")
        return
    rid = datagram[11]
    for raw in answers:
        report.answers += 1
        try:
            ans = decode_answer(raw)
        except ProtocolError as exc:
            report.fail(datagram, f"invalid answer {raw.hex()}: {exc}")
            continue
        if ans.request_id != rid:
            report.fail(datagram, f"answer id {ans.request_id} != request id {rid}")
        if ans.division != division:
            report.fail(datagram, f"answer division {ans.division} on the division-{division} port")
        # Inside a file transfer a follow-up packet (ACK 1) is answered in the transfer's service.
        follow_up = division == Division.FILE and datagram[10] == 1
        if not follow_up and ans.service != (datagram[29] | 0x80):
            report.fail(datagram, f"answer service 0x{ans.service:02X} for request service 0x{datagram[29]:02X}")
        if ans.status not in ANSWER_STATUSES:
            report.fail(datagram, f"undefined status 0x{ans.status:02X}")
        if ans.status and ans.data:
            report.fail(datagram, "an error answer with data")


def fuzz(target: str, count: int, seed: int = 0, report_every: Callable[[Report], None] | None = None) -> Report:
    """Run ``count`` inputs against ``target`` ("codec" or "sim") in this process."""
    from hses_tui.sim import SimConfig, Simulator

    report = Report(target)
    seeds = seed_requests() + (seed_answers() if target == "codec" else [])
    gen = Generator(seed, seeds)
    rng = random.Random(seed + 1)
    fallback = _Fallback()
    sim_log = logging.getLogger("hses_tui.sim")
    sim_log.addHandler(fallback)
    sim_log.propagate = False
    old_handler = signal.signal(signal.SIGALRM, _alarm)
    sim: Any = None
    started = time.monotonic()
    configs = [SimConfig(motion=False), SimConfig(motion=False, model="dx100", error_style="cip"),
               SimConfig(motion=False, demo=True, hostile_names=True, invalid_text=True, duplicates="replay"),
               SimConfig(motion=False, model="fs100", files_need_remote=True, empty_pattern="error")]
    try:
        for n in range(count):
            if target == "sim" and n % 20_000 == 0:
                sim = Simulator(configs[(n // 20_000) % len(configs)])  # fresh state now and then
            datagram = gen.next()
            signal.setitimer(signal.ITIMER_REAL, HANG_S)
            try:
                if target == "codec":
                    check_codec(datagram, report, rng)
                else:
                    before = len(fallback.records)
                    division = Division.FILE if rng.random() < 0.25 else Division.ROBOT
                    handler = sim.handle_file if division == Division.FILE else sim.handle_robot
                    try:
                        answers = handler(datagram, ("127.0.0.1", 40000 + rng.randrange(4)))
                    except Hang:
                        raise
                    except Exception as exc:
                        report.fail(datagram, f"handler raised {type(exc).__name__}: {exc}")
                        answers = []
                    if len(fallback.records) > before:
                        report.fail(datagram, "simulator fallback: " + fallback.records[-1][-300:])
                    check_answers(datagram, answers, division, report)
            except Hang:
                report.hangs += 1
                report.fail(datagram, f"no result within {HANG_S} s")
            finally:
                signal.setitimer(signal.ITIMER_REAL, 0)
            report.inputs += 1
            if report_every is not None and n and n % 100_000 == 0:
                report.seconds = time.monotonic() - started
                report_every(report)
    finally:
        signal.signal(signal.SIGALRM, old_handler)
        sim_log.removeHandler(fallback)
        sim_log.propagate = True
    report.seconds = time.monotonic() - started
    return report


def _worker(args: tuple[str, int, int]) -> Report:
    target, count, seed = args
    return fuzz(target, count, seed)


def fuzz_parallel(target: str, count: int, workers: int = 2, seed: int = 0) -> Report:
    """Split ``count`` inputs over ``workers`` processes (different seeds); merged report."""
    import multiprocessing

    if workers <= 1:
        return fuzz(target, count, seed)
    share = [count // workers + (1 if i < count % workers else 0) for i in range(workers)]
    with multiprocessing.get_context("fork").Pool(workers) as pool:
        reports = pool.map(_worker, [(target, share[i], seed + 1000 * i) for i in range(workers)])
    total = Report(target)
    for r in reports:
        total.merge(r)
    return total
