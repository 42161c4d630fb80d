"""The simulated controller: state + the datagram handlers of both ports, sans-IO (PROTOCOL.md §11)."""

from __future__ import annotations

import heapq
import logging
import struct
import time
from collections import Counter
from typing import Any, Callable

from hses_tui.protocol import AnswerPacket, Division, ProtocolError, RequestPacket, decode_request

from . import control, readers, variables
from .commands import SET_ALL, SET_SINGLE, WRITE_PLURAL, Spec
from .config import SimConfig
from .files import FileService
from .motion import Motion
from .refusal import SIZE_ERROR, Refusal, bad_attribute, bad_command, bad_instance, bad_service
from .seed import seed_state
from .state import ControllerState

log = logging.getLogger(__name__)

Address = tuple[Any, ...]
_HEADER = struct.Struct("<4sHHBBBBI8sHHBBH")


class Counters:
    """What the controller received and did, so a test can prove a write happened exactly once.

    ``executed[(command, service)]`` counts requests answered with status 0 (file port: command 0);
    ``refused[(command, code)]`` error answers (code = added status, or the status when it has none);
    ``writes`` lists applied variable / register / I/O writes as (address, value), e.g. ("B005", 200);
    ``controls`` lists control actions, e.g. ("servo", True), ("select", "WELD-A01"), ("start", b"...");
    ``files`` lists completed file operations, e.g. ("load", "NEWJOB.JBI"), ("delete", ...), ("save", ...);
    ``received`` / ``answered`` / ``dropped`` count datagrams.
    """

    def __init__(self) -> None:
        self.executed: Counter[tuple[int, int]] = Counter()
        self.refused: Counter[tuple[int, int]] = Counter()
        self.writes: list[tuple[str, Any]] = []
        self.controls: list[tuple[str, Any]] = []
        self.files: list[tuple[str, str]] = []
        self.received = 0
        self.answered = 0
        self.dropped = 0

    def reset(self) -> None:
        self.__init__()  # type: ignore[misc]


class Simulator:
    """A fake controller: ``handle_robot`` / ``handle_file`` turn one datagram into the answers to send."""

    def __init__(self, config: SimConfig | None = None, clock: Callable[[], float] = time.monotonic) -> None:
        self.config = config or SimConfig()
        self.clock = clock
        self.state = ControllerState(self.config)
        seed_state(self.state)
        self.counters = Counters()
        self.motion = Motion(self)
        self.files = FileService(self)
        self._commands: dict[int, Spec] = {}
        for module in (readers, variables, control):
            self._commands.update(module.commands(self))
        self._replay: dict[tuple[Address, int], tuple[bytes, bytes]] = {}
        self._timers: list[tuple[float, int, Callable[[ControllerState], Any]]] = []
        self._timer_seq = 0

    # -- time -----------------------------------------------------------------------------------------
    def tick(self, dt_seconds: float) -> None:
        """Advance time: moving axes, job line / step while running, hour meters, demo alarms,
        and the actions scheduled with ``after``."""
        self.motion.tick(dt_seconds)
        while self._timers and self._timers[0][0] <= self.state.clock:
            _, _, action = heapq.heappop(self._timers)
            action(self.state)

    def after(self, seconds: float, action: Callable[[ControllerState], Any]) -> None:
        """Run ``action(state)`` once simulated time has advanced ``seconds`` (e.g. raise an alarm
        in the middle of a poll: ``sim.after(2.0, lambda st: st.raise_alarm(4107, "OUT OF RANGE"))``)."""
        self._timer_seq += 1
        heapq.heappush(self._timers, (self.state.clock + seconds, self._timer_seq, action))

    # -- robot port (10040) -----------------------------------------------------------------------------
    def handle_robot(self, datagram: bytes, addr: Address = ("127.0.0.1", 0)) -> list[bytes]:
        """Answers to send for one datagram received on the robot-control port (usually 0 or 1)."""
        self.counters.received += 1
        req, early = self.check_frame(datagram, Division.ROBOT)
        if req is None:
            return self._out(early)
        if self.config.duplicates == "replay" and self._is_change(req):
            cached = self._replay.get((addr, req.request_id))
            if cached and cached[0] == bytes(datagram):
                return self._out([cached[1]])
        answer = self.answer_robot(req)
        if self.config.duplicates == "replay" and self._is_change(req):
            self._replay[(addr, req.request_id)] = (bytes(datagram), answer)
        return self._out([answer])

    def _is_change(self, req: RequestPacket) -> bool:
        return req.service in (SET_ALL, SET_SINGLE, WRITE_PLURAL)

    def _out(self, answers: list[bytes]) -> list[bytes]:
        if answers:
            self.counters.answered += len(answers)
        else:
            self.counters.dropped += 1
        return answers

    def check_frame(self, datagram: bytes, division: int) -> tuple[RequestPacket | None, list[bytes]]:
        """§11.1 steps 1-7: (request, []) when the frame is sound, else (None, error answer or nothing)."""
        data = bytes(datagram)
        if len(data) < 32:
            return None, []
        ident, header_size, size, _r1, div, ack, rid, block, _r2, _cmd, _inst, _attr, service, _pad = \
            _HEADER.unpack_from(data)

        def error(code: int) -> tuple[None, list[bytes]]:
            return None, [AnswerPacket(division, rid, service | 0x80, 0x1F, (code,)).encode()]

        if ident != b"YERC":
            return error(0xE4A6) if self.config.bad_identifier == "answer" else (None, [])
        if header_size != 32:
            return error(0xE4A5)
        if size > 479:
            return error(0xE49E)
        if size != len(data) - 32:
            return error(0xE4A7)
        if div != division:
            return error(0xE4A3)
        if division == Division.ROBOT and ack != 0:
            return None, []  # an ACK=1 packet on 10040 is never a request
        if division == Division.ROBOT and block != 0:
            return error(0xE4A1)
        try:
            return decode_request(data), []
        except ProtocolError as exc:
            return (None, []) if exc.code is None else error(exc.code)

    def answer_robot(self, req: RequestPacket) -> bytes:
        """Steps 8-15 for a well-framed request: the one answer datagram."""
        try:
            data = self._execute(req)
        except Refusal as refusal:
            code = refusal.added[0] if refusal.added else refusal.status
            self.counters.refused[(req.command, code)] += 1
            return AnswerPacket(Division.ROBOT, req.request_id, req.service | 0x80, refusal.status,
                                refusal.added).encode()
        except Exception:  # a bug must not take the controller down; answer "other error"
            log.exception("simulator failed on command 0x%X", req.command)
            self.counters.refused[(req.command, 0xCFFF)] += 1
            return AnswerPacket(Division.ROBOT, req.request_id, req.service | 0x80, 0x1F, (0xCFFF,)).encode()
        self.counters.executed[(req.command, req.service)] += 1
        return AnswerPacket(Division.ROBOT, req.request_id, req.service | 0x80, 0, (), data).encode()

    def _execute(self, req: RequestPacket) -> bytes:
        cfg = self.config
        spec = self._commands.get(req.command)
        if spec is None:
            raise bad_command(cfg)
        if req.service not in spec.services:
            raise bad_service(cfg)
        if not spec.instance_ok(self, req.instance):
            raise bad_instance(cfg)
        if not spec.attribute_ok(req.service, req.attribute):
            raise bad_attribute(cfg)
        if spec.kind == "read" and req.data:
            raise Refusal(SIZE_ERROR)  # reads carry no request data (§5.0)
        return spec.handler(self, req)

    def knows(self, command: int) -> bool:
        """Whether this model answers the command (0x8C on a DX100 does not exist)."""
        return command in self._commands

    # -- file port (10041) ---------------------------------------------------------------------------------
    def handle_file(self, datagram: bytes, addr: Address = ("127.0.0.1", 0)) -> list[bytes]:
        """Answers to send for one datagram received on the file-control port."""
        self.counters.received += 1
        req, early = self.check_frame(datagram, Division.FILE)
        if req is None:
            return self._out(early)
        try:
            return self._out(self.files.handle(req, addr))
        except Exception:  # as on the robot port: a bug answers "other error", never kills the server
            log.exception("simulator failed on file service 0x%X", req.service)
            self.files.sessions.pop((addr, req.request_id), None)
            return self._out([AnswerPacket(Division.FILE, req.request_id, req.service | 0x80, 0x1F,
                                           (0xCFFF,)).encode()])
