"""One robot-control exchange described without doing it: what to send, how to read the answer."""

from __future__ import annotations

from enum import Enum
from typing import Callable, Generic, TypeVar

from ._plain import Frozen, _set
from .errors import ControllerError, ProtocolError, UnknownStatus
from .framing import ANSWER_STATUSES, AnswerPacket, Division, RequestPacket

T = TypeVar("T")
_REQUEST_ID_OFFSET = 11


class Kind(Enum):
    """What an operation does to the controller. Only READ is safe to resend (PROTOCOL.md §10)."""

    READ = "read"
    WRITE = "write"  # changes data: variables, registers, network inputs, files
    CONTROL = "control"  # changes what the robot does: reset, hold, servo, cycle, select, start, moves


class Operation(Frozen, Generic[T]):
    """A request on the robot port (division 1) and the decoder of its answer's data part.
    Frozen, hashable, == and repr over the fields (_plain.py); the datagrams are caches."""

    _FIELDS = __match_args__ = ("command", "instance", "attribute", "service", "payload", "kind",
                                "label", "decode")
    __slots__ = (*_FIELDS, "_datagrams", "_template")
    command: int
    instance: int
    attribute: int
    service: int
    payload: bytes
    kind: Kind
    label: str
    decode: Callable[[bytes], T]

    def __init__(self, command: int, instance: int, attribute: int, service: int, payload: bytes,
                 kind: Kind, label: str, decode: Callable[[bytes], T]) -> None:
        _set(self, "command", command)
        _set(self, "instance", instance)
        _set(self, "attribute", attribute)
        _set(self, "service", service)
        _set(self, "payload", payload)
        _set(self, "kind", kind)
        _set(self, "label", label)
        _set(self, "decode", decode)

    @property
    def retryable(self) -> bool:
        return self.kind is Kind.READ

    def request(self, request_id: int) -> RequestPacket:
        return RequestPacket(Division.ROBOT, request_id, self.command, self.instance, self.attribute,
                             self.service, self.payload)

    def datagram(self, request_id: int) -> bytes:
        """``self.request(request_id).encode()``, from bytes built once per operation.

        The request id is the one byte that differs between two sends of the same operation
        (offset 11, PROTOCOL.md §1.1), and the dashboard sends the same few operations ten times
        a second: patching that byte costs a fifth of building the packet again, and a datagram
        made for an id is kept for the next send on that id (256 at most per operation).
        """
        try:
            made = self._datagrams[request_id]  # IndexError, TypeError: not an id (checked below)
            if made is not None and request_id >= 0:  # -1 .. -256 would index from the end
                return made  # the same operation sent again on an id it had before
        except AttributeError:
            _set(self, "_datagrams", [None] * 256)  # caches, not fields: frozen
            _set(self, "_template", self.request(0).encode())
        except (IndexError, TypeError):
            pass
        if type(request_id) is not int or not 0 <= request_id <= 0xFF:
            raise ValueError(f"request id {request_id!r} is not an integer 0-255")
        patched = bytearray(self._template)
        patched[_REQUEST_ID_OFFSET] = request_id
        made = self._datagrams[request_id] = bytes(patched)
        return made

    def result(self, answer: AnswerPacket) -> T:
        """The value the answer carries; ControllerError for an error answer, ProtocolError for a bad one."""
        if answer.status or answer.division != 1 or answer.service != self.service | 0x80:
            self._refuse(answer.division, answer.service, answer.status, answer.added_status)
        try:
            return self.decode(answer.data)
        except ProtocolError as exc:
            raise ProtocolError(f"{self.label}: {exc}", exc.code) from None

    def _refuse(self, division: int, service: int, status: int, added: tuple[int, ...]) -> None:
        """The answer is not this request's value: raise what it is instead, checks in order."""
        if division != 1:
            raise ProtocolError("answer from the file-control division to a robot-control request")
        if service != (self.service | 0x80):
            raise ProtocolError(
                f"answer service 0x{service:02X} does not match request service 0x{self.service:02X}"
            )
        if status not in ANSWER_STATUSES:  # an answer, but neither done nor refused
            outcome = "" if self.kind is Kind.READ else ": outcome unknown"
            raise UnknownStatus(f"{self.label}: answered with unknown status 0x{status:02X}"
                                f"{outcome} (PROTOCOL.md §3.1 does not define it)", status)
        raise ControllerError(status, added, self.label)


def no_data(data: bytes) -> None:
    """Decoder for write and control answers: success carries no data (§5)."""
    return None


def plural_write_count(data: bytes) -> int | None:
    """Plural write answers echo the 4-byte count, or are empty (fizyr): accept both (§6)."""
    if not data:
        return None
    if len(data) != 4:
        raise ProtocolError(f"plural write answer: expected 0 or 4 bytes, got {len(data)}")
    return int.from_bytes(data, "little")
