"""The 32-byte HSES header and its request / answer sub-headers (PROTOCOL.md §1)."""

from __future__ import annotations

import struct
from enum import IntEnum
from typing import NamedTuple

from .errors import ProtocolError

IDENTIFIER = b"YERC"
HEADER_SIZE = 32
MAX_DATA = 479  # 0x1DF: the data part of one datagram (§0)
LAST_BLOCK = 0x8000_0000  # bit 31 of the block number marks the last (or only) answer block
RESERVE_1 = 0x03
RESERVE_2 = b"99999999"

# The whole 32-byte header in one (un)pack, the hot path of every request and file block (bench/):
# identifier, header size, data size, reserve 1, division, ack, request id, block, reserve 2, then
# request: command, instance, attribute, service, padding;
# answer: service, status, added-status size, padding, added status 1, added status 2.
_REQUEST = struct.Struct("<4sHHBBBBI8sHHBBH")
_ANSWER = struct.Struct("<4sHHBBBBI8sBBBBHH")
# The answer's fields a decoder looks at (reserve 1, reserve 2 and the padding skipped); the
# identifier and the header size as one 6-byte string: one comparison on the path of every answer.
_ANSWER_FIELDS = struct.Struct("<6sHxBBBI8xBBBxHH")
_HEAD = IDENTIFIER + HEADER_SIZE.to_bytes(2, "little")
_tuple_new = tuple.__new__


class Division(IntEnum):
    """Processing division: which port and which half of the protocol (§1)."""

    ROBOT = 1
    FILE = 2


class Service(IntEnum):
    """Service codes (§2). Answers carry ``service | 0x80``."""

    GET_ALL = 0x01
    SET_ALL = 0x02
    GET_SINGLE = 0x0E
    SET_SINGLE = 0x10
    READ_PLURAL = 0x33
    WRITE_PLURAL = 0x34
    FILE_DELETE = 0x09
    FILE_LOAD = 0x15
    FILE_SAVE = 0x16
    FILE_LIST = 0x32


def _check_byte(name: str, value: int) -> None:
    if not 0 <= value <= 0xFF:
        raise ValueError(f"{name} must fit in one byte, got {value}")


def _check_data(data: bytes) -> None:
    if len(data) > MAX_DATA:
        raise ValueError(f"data part of {len(data)} bytes exceeds the {MAX_DATA}-byte limit")


# The two packet layouts are named tuples: as immutable as a frozen dataclass, and made in one
# ``tuple.__new__`` where a frozen dataclass sets each field through ``object.__setattr__`` (an
# answer is decoded for every request and file block: bench/codec.py). Built by hand they are
# checked; built by the decoders (fields out of a struct of matching widths) they need no check.
class _RequestFields(NamedTuple):
    division: int
    request_id: int
    command: int
    instance: int
    attribute: int
    service: int
    data: bytes = b""
    ack: int = 0
    block: int = 0


class RequestPacket(_RequestFields):
    """A datagram in the request layout: a client's request, or its ACK / data block in a file transfer."""

    __slots__ = ()

    def __new__(cls, division: int, request_id: int, command: int, instance: int, attribute: int,
                service: int, data: bytes = b"", ack: int = 0, block: int = 0) -> "RequestPacket":
        # One combined test on the hot path; the precise message only when it fails.
        if not (0 <= request_id <= 0xFF and 0 <= attribute <= 0xFF and 0 <= service <= 0xFF):
            _check_byte("request id", request_id)
            _check_byte("attribute", attribute)
            _check_byte("service", service)
        if not 0 <= command <= 0xFFFF or not 0 <= instance <= 0xFFFF:
            raise ValueError("command and instance must fit in 16 bits")
        _check_data(data)
        return _tuple_new(cls, (division, request_id, command, instance, attribute, service, data,
                                ack, block))

    def encode(self) -> bytes:
        data = self.data
        return _REQUEST.pack(IDENTIFIER, HEADER_SIZE, len(data), RESERVE_1, self.division, self.ack,
                             self.request_id, self.block, RESERVE_2, self.command, self.instance,
                             self.attribute, self.service, 0) + data


class _AnswerFields(NamedTuple):
    division: int
    request_id: int
    service: int
    status: int = 0
    added_status: tuple[int, ...] = ()
    data: bytes = b""
    block: int = LAST_BLOCK
    ack: int = 1


class AnswerPacket(_AnswerFields):
    """A datagram in the answer layout: the controller's answer, data block or ACK (§1.2)."""

    __slots__ = ()

    def __new__(cls, division: int, request_id: int, service: int, status: int = 0,
                added_status: tuple[int, ...] = (), data: bytes = b"", block: int = LAST_BLOCK,
                ack: int = 1) -> "AnswerPacket":
        # One combined test on the hot path (the simulator builds every answer here).
        if not (0 <= request_id <= 0xFF and 0 <= service <= 0xFF and 0 <= status <= 0xFF):
            _check_byte("request id", request_id)
            _check_byte("service", service)
            _check_byte("status", status)
        if added_status and (len(added_status) > 2 or any(not 0 <= w <= 0xFFFF for w in added_status)):
            raise ValueError("added status is at most two 16-bit words")
        _check_data(data)
        return _tuple_new(cls, (division, request_id, service, status, added_status, data, block,
                                ack))

    @property
    def ok(self) -> bool:
        return self.status == 0

    @property
    def code(self) -> int:
        """The first added-status word, 0 when there is none."""
        return self.added_status[0] if self.added_status else 0

    @property
    def last(self) -> bool:
        return bool(self.block & LAST_BLOCK)

    def encode(self) -> bytes:
        words = tuple(self.added_status) + (0, 0)
        data = self.data
        return _ANSWER.pack(IDENTIFIER, HEADER_SIZE, len(data), RESERVE_1, self.division, self.ack,
                            self.request_id, self.block, RESERVE_2, self.service, self.status,
                            len(self.added_status), 0, words[0], words[1]) + data


#: The status bytes a controller answers with (PROTOCOL.md §3.1).
ANSWER_STATUSES = frozenset((0x00, 0x08, 0x09, 0x1F, 0x28))


def _check_common(datagram: bytes, ident: bytes, header_size: int, data_size: int, division: int,
                  ack: int) -> None:
    """The common header checks, in the order a controller applies them (PROTOCOL.md §11.1)."""
    if ident != IDENTIFIER:
        raise ProtocolError(f"identifier {ident!r} is not 'YERC'", code=0xE4A6)
    if header_size != HEADER_SIZE:
        raise ProtocolError(f"header size {header_size} is not 32", code=0xE4A5)
    if data_size > MAX_DATA:
        raise ProtocolError(f"data size {data_size} exceeds {MAX_DATA}", code=0xE49E)
    if data_size != len(datagram) - HEADER_SIZE:
        raise ProtocolError(
            f"data size field says {data_size} bytes but {len(datagram) - HEADER_SIZE} follow the header",
            code=0xE4A7,
        )
    if division not in (Division.ROBOT, Division.FILE):
        raise ProtocolError(f"unknown processing division {division}", code=0xE4A3)
    if ack not in (0, 1):
        raise ProtocolError(f"ACK field {ack} is neither 0 nor 1", code=0xE4A2)


def _as_bytes(datagram: bytes) -> bytes:
    if type(datagram) is not bytes:
        if not isinstance(datagram, (bytes, bytearray, memoryview)):
            raise ProtocolError("a datagram must be bytes")
        datagram = bytes(datagram)
    if len(datagram) < HEADER_SIZE:
        raise _too_short(datagram)
    return datagram


def _too_short(datagram: bytes) -> ProtocolError:
    return ProtocolError(f"datagram of {len(datagram)} bytes is shorter than the 32-byte header")


def decode_request(datagram: bytes) -> RequestPacket:
    """Parse a datagram laid out as a request. Raises ProtocolError for anything malformed."""
    datagram = _as_bytes(datagram)
    (ident, header_size, data_size, _r1, division, ack, request_id, block, _r2, command, instance, attribute,
     service, _pad) = _REQUEST.unpack_from(datagram)
    if ident != IDENTIFIER or header_size != HEADER_SIZE or data_size != len(datagram) - HEADER_SIZE or \
            data_size > MAX_DATA or division not in (1, 2) or ack not in (0, 1):
        _check_common(datagram, ident, header_size, data_size, division, ack)
    # Every field came out of a struct of matching widths: RequestPacket's checks cannot fail.
    return _tuple_new(RequestPacket, (division, request_id, command, instance, attribute, service,
                                      datagram[HEADER_SIZE:], ack, block))


def _check_answer(datagram: bytes, ident: bytes, header_size: int, data_size: int, division: int,
                  ack: int, service: int, status: int, size: int) -> None:
    """Every check of an answer's header in order, each with its own message (the slow path)."""
    _check_common(datagram, ident, header_size, data_size, division, ack)
    if ack != 1:
        raise ProtocolError("an answer must have ACK = 1")
    if not service & 0x80:
        raise ProtocolError(f"answer service 0x{service:02X} lacks bit 7")
    if size > 2:
        raise ProtocolError(f"added-status size {size} is more than two words")
    # §3.1 defines only ANSWER_STATUSES. An undefined one is still an answer, on either port
    # (Operation.result and the file transfers report it: a read's protocol error, a write's,
    # load's or delete's unknown outcome), never silence and never a refusal (a "refused" write
    # may have been applied: docs/RELIABILITY.md).
    if status == 0 and size:
        raise ProtocolError("a normal answer (status 0) carries an added status")


_NO_WORDS = ()


def decode_answer(datagram: bytes) -> AnswerPacket:
    """Parse a datagram laid out as an answer. Raises ProtocolError for anything malformed."""
    if type(datagram) is not bytes:
        datagram = _as_bytes(datagram)
    try:
        (head, data_size, division, ack, request_id, block, service, status, size, word1,
         word2) = _ANSWER_FIELDS.unpack_from(datagram)
    except struct.error:  # shorter than the header (no length test on the path of every answer)
        raise _too_short(datagram) from None
    # One comparison of every field on the path of every answer (the 8-bit and 16-bit fields
    # come out of the struct in range); the checks one by one, each with its message, only when
    # one fails.
    if head != _HEAD or data_size != len(datagram) - HEADER_SIZE or data_size > MAX_DATA \
            or ack != 1 or not 0 < division < 3 or not service & 0x80 or size > (2 if status else 0):
        _check_answer(datagram, head[:4], int.from_bytes(head[4:], "little"), data_size, division,
                      ack, service, status, size)
    return _tuple_new(AnswerPacket, (division, request_id, service, status,
                                     _NO_WORDS if not size else (word1,) if size == 1 else (word1, word2),
                                     datagram[HEADER_SIZE:], block, ack))
