"""File control (division 2, port 10041): list, save, load, delete with block ACKs (PROTOCOL.md §9, §10)."""

from __future__ import annotations

import random
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from hses_tui.protocol import LAST_BLOCK, MAX_DATA, AnswerPacket, Division, RequestPacket

from .refusal import bad_command

if TYPE_CHECKING:
    from .simulator import Simulator

DELETE, LOAD, SAVE, LIST = 0x09, 0x15, 0x16, 0x32
CMOS_BACKUP = b"/SPDRV/CMOSBK.BIN"
_SEQ = 0x7FFF_FFFF


class FileRefusal(Exception):
    """A file request refused with 0x1F and this added status (§3.2 Exxx, 2xxx, 5xxx)."""

    def __init__(self, code: int) -> None:
        super().__init__(f"0x{code:04X}")
        self.code = code


@dataclass
class Outgoing:
    """A list or save: the controller sends blocks and waits for each ACK."""

    service: int
    name: str
    blocks: list[tuple[int, bytes]]  # (block number incl. bit 31 on the last, chunk)
    sent: int = 0  # index of the newest block sent
    touched: float = 0.0
    endless: bool = False  # a fault: the blocks again and again, never the last (issue 9)

    def block(self, index: int) -> tuple[int, bytes]:
        if not self.endless:
            return self.blocks[index]
        return index + 1, self.blocks[index % len(self.blocks)][1]

    def is_last(self, index: int) -> bool:
        return not self.endless and index == len(self.blocks) - 1


@dataclass
class Incoming:
    """A load: the client sends blocks, the controller ACKs each."""

    name: bytes
    chunks: list[bytes] = field(default_factory=list)
    received: int = 0  # newest block number received (without bit 31)
    last_block: int = 0  # that block's number as sent (for a re-ACK)
    touched: float = 0.0
    done_answer: bytes | None = None  # answer to the final block, repeated if the block is repeated


def split(data: bytes, size: int = MAX_DATA) -> list[tuple[int, bytes]]:
    """Blocks of ``size`` (479) bytes numbered 1, 2, ..., the last OR-ed with bit 31; an empty result is
    one block 0x8000_0001 (§9.3)."""
    chunks = [data[i:i + size] for i in range(0, len(data), size)] or [b""]
    return [((n + 1) | (LAST_BLOCK if n == len(chunks) - 1 else 0), chunk) for n, chunk in enumerate(chunks)]


class FileService:
    """File sessions keyed by (client address, request id)."""

    def __init__(self, sim: "Simulator") -> None:
        self.sim = sim
        self.sessions: dict[tuple[Any, int], Outgoing | Incoming] = {}

    def abort_all(self) -> None:
        """A restart drops every transfer in progress."""
        self.sessions.clear()

    def _expire(self, now: float) -> None:
        # ``sessions`` is in the order of last touch (``_touch``), so only the oldest are looked
        # at: a scan of every session per datagram cost the simulator more than the transfer
        # once thousands of finished loads waited out their timeout (benchmark 4).
        timeout = self.sim.config.file_session_timeout
        sessions = self.sessions
        while sessions:
            key = next(iter(sessions))
            if now - sessions[key].touched <= timeout:
                return
            del sessions[key]

    def _touch(self, key: tuple[Any, int], session: "Outgoing | Incoming", now: float) -> None:
        session.touched = now
        del self.sessions[key]
        self.sessions[key] = session  # to the end: the newest

    @staticmethod
    def _answer(rid: int, service: int, data: bytes = b"", block: int = LAST_BLOCK, status: int = 0,
                added: tuple[int, ...] = ()) -> bytes:
        return AnswerPacket(Division.FILE, rid, service | 0x80, status, added, data, block).encode()

    def _error(self, req: RequestPacket, code: int) -> list[bytes]:
        self.sim.counters.refused[(0, code)] += 1
        return [self._answer(req.request_id, req.service, status=0x1F, added=(code,))]

    def handle(self, req: RequestPacket, addr: Any) -> list[bytes]:
        answers = self._handle(req, addr)
        status = self.sim.config.file_answer_status
        if status is None or not answers:
            return answers
        return [self._undefined_status(answer, status) for answer in answers]

    def _undefined_status(self, answer: bytes, status: int) -> bytes:
        """``file_answer_status``: a normal answer leaves with a status byte §3.1 does not define
        (byte 25); with ``file_answer_status_on="last"`` only one that ends an operation (bit 31)."""
        if answer[25] != 0:
            return answer  # a refusal stays a refusal
        if self.sim.config.file_answer_status_on == "last" and not answer[15] & 0x80:
            return answer  # block number (bytes 12-15, little-endian) without bit 31
        return answer[:25] + bytes([status]) + answer[26:]

    def _handle(self, req: RequestPacket, addr: Any) -> list[bytes]:
        now = self.sim.clock()
        self._expire(now)
        key = (addr, req.request_id)
        if req.ack == 1:
            session = self.sessions.get(key)
            if session is None:
                return []  # nothing in progress for this client and id: a stray packet
            self._touch(key, session, now)
            if isinstance(session, Outgoing):
                return self._client_ack(req, key, session)
            return self._client_data(req, key, session)
        if req.block != 0:
            return self._error(req, 0xE4A1)
        self.sessions.pop(key, None)
        try:
            return self._request(req, key, now)
        except FileRefusal as refusal:
            return self._error(req, refusal.code)

    # -- new requests ---------------------------------------------------------------------------------
    def _name(self, req: RequestPacket) -> bytes:
        name = req.data
        if not name or b"\x00" in name:
            raise FileRefusal(0xE49D)  # a trailing NUL gave E49D on real hardware [H]
        return name

    def _request(self, req: RequestPacket, key: tuple[Any, int], now: float) -> list[bytes]:
        cfg, st = self.sim.config, self.sim.state
        if req.service not in (DELETE, LOAD, SAVE, LIST):
            refusal = bad_command(cfg)
            code = refusal.added[0] if refusal.added else None
            if code is None:
                return [self._answer(req.request_id, req.service, status=refusal.status)]
            raise FileRefusal(code)
        if cfg.files_need_remote and not st.remote:
            raise FileRefusal(0xE2B2)
        rid = req.request_id
        if req.service == LIST:
            pattern = req.data.rstrip(b"\x00")
            if not pattern:
                if cfg.empty_pattern == "error":
                    raise FileRefusal(0xE2A7)
                pattern = b"*.JBI"  # the manual: no pattern lists the jobs
            names = st.files.match(pattern)
            if not names and cfg.no_match == "error":
                raise FileRefusal(0xE2A7)
            return self._send(req, key, now, "list", b"".join(n + b"\r\n" for n in names))
        name = self._name(req)
        text_name = name.decode(st.encoding, errors="replace")
        if req.service == SAVE:
            if name.upper() == CMOS_BACKUP:
                data = random.Random(cfg.seed).randbytes(cfg.cmos_backup_size)
            else:
                data = st.files.get(name)
                if data is None:
                    raise FileRefusal(cfg.missing_file_error)
                if not data:
                    raise FileRefusal(0xE29C)
            return self._send(req, key, now, text_name, data)
        if req.service == DELETE:
            self._check_change(name)
            if name not in st.files:
                raise FileRefusal(cfg.missing_file_error)
            st.files.delete(name)
            self.sim.counters.executed[(0, DELETE)] += 1
            self.sim.counters.files.append(("delete", text_name))
            return [self._answer(rid, DELETE)]
        # LOAD: accept with an ACK of block 0 (no bit 31, §9.2), then the client sends data blocks.
        if b"/" in name or b"\\" in name or b".." in name:
            raise FileRefusal(0xE2A0)
        self._check_change(name)
        if not cfg.file_overwrite and name in st.files:
            raise FileRefusal(0xE28C)
        self.sessions[key] = Incoming(name, touched=now)
        return [self._answer(rid, LOAD, block=cfg.load_answer_block)]

    def _check_change(self, name: bytes) -> None:
        """Load / delete preconditions: TEACH if configured, not the job being played back."""
        cfg, st = self.sim.config, self.sim.state
        if cfg.files_need_teach and st.mode == "PLAY":
            raise FileRefusal(0x2080)
        if st.running and name.upper() == st.job.job.upper() + b".JBI":
            raise FileRefusal(0x2090)  # file being accessed by another function

    def _send(self, req: RequestPacket, key: tuple[Any, int], now: float, name: str, data: bytes) -> list[bytes]:
        cfg = self.sim.config
        endless = cfg.endless_list if req.service == LIST else cfg.endless_download
        session = Outgoing(req.service, name, split(data or b"\r\n", cfg.file_block_size) if endless
                           else split(data, cfg.file_block_size), touched=now, endless=endless)
        self.sessions[key] = session
        self.sim.counters.executed[(0, req.service)] += 1
        block, chunk = session.block(0)
        return [self._answer(req.request_id, req.service, chunk, block)]

    # -- follow-ups -------------------------------------------------------------------------------------
    def _client_ack(self, req: RequestPacket, key: tuple[Any, int], s: Outgoing) -> list[bytes]:
        acked = req.block & _SEQ
        index = acked - 1
        if not 0 <= index <= s.sent:
            del self.sessions[key]
            return self._error(req, 0xE4A1)  # an ACK for a block never sent
        if s.is_last(index):
            del self.sessions[key]  # the last block is acknowledged: done, nothing more to send
            if s.service == SAVE:
                self.sim.counters.files.append(("save", s.name))
            return []
        # the ACK of block k (first time or repeated) asks for block k + 1 (§10)
        s.sent = max(s.sent, index + 1)
        block, chunk = s.block(index + 1)
        return [self._answer(req.request_id, s.service, chunk, block)]

    def _client_data(self, req: RequestPacket, key: tuple[Any, int], s: Incoming) -> list[bytes]:
        number, last = req.block & _SEQ, bool(req.block & LAST_BLOCK)
        rid = req.request_id
        if s.done_answer is not None:
            return [s.done_answer] if number == s.received else []
        if number == s.received and number > 0:
            return [self._answer(rid, LOAD, block=s.last_block)]  # repeated block: re-ACK, do not append
        if 0 < number < s.received and self.sim.config.repeated_block == "ignore":
            return []  # a late network repeat of a block already ACKed (§10): nothing to do
        if number != s.received + 1:
            del self.sessions[key]
            return self._error(req, 0xE4A1)
        s.chunks.append(req.data)
        s.received, s.last_block = number, req.block
        if not last:
            return [self._answer(rid, LOAD, block=req.block)]
        data = b"".join(s.chunks)
        code = self._validate(s.name, data)
        if code:
            self.sim.counters.refused[(0, code)] += 1
            s.done_answer = self._answer(rid, LOAD, status=0x1F, added=(code,))
        else:
            self.sim.state.files.put(s.name, data)
            self.sim.counters.executed[(0, LOAD)] += 1
            self.sim.counters.files.append(("load", s.name.decode(self.sim.state.encoding, errors="replace")))
            s.done_answer = self._answer(rid, LOAD, block=req.block)
        return [s.done_answer]

    def _validate(self, name: bytes, data: bytes) -> int:
        """The controller parses a loaded job after its last block (§9.3): 5xxx on syntax errors."""
        if not self.sim.config.validate_jobs or not name.upper().endswith(b".JBI"):
            return 0
        rows = [r.strip() for r in data.replace(b"\r\n", b"\n").split(b"\n")]
        if not rows or rows[0] != b"/JOB":
            return 0x5170
        if b"NOP" not in rows or b"END" not in rows:
            return 0x5130
        return 0
