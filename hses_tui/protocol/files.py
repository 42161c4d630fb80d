"""File control on port 10041 (PROTOCOL.md §9): packets of the list / save / load / delete flows.

Every packet of one transfer shares the request id. The controller's data blocks are numbered 1, 2, ...
with bit 31 on the last; each is ACKed by the client with the same block number (and vice versa for loads).
"""

from __future__ import annotations

import re
import struct

from .errors import InvalidRequest
from .framing import (HEADER_SIZE, IDENTIFIER, LAST_BLOCK, MAX_DATA, RESERVE_1, RESERVE_2, AnswerPacket, Division,
                      RequestPacket, Service)
from .text import DEFAULT_ENCODING, check_encoding, unsafe_character

FILE_SERVICES = (Service.FILE_DELETE, Service.FILE_LOAD, Service.FILE_SAVE, Service.FILE_LIST)
MAX_NAME = 36  # a 32-character job name plus ".JBI" (§4.1, §9.5)
BLOCK_MASK = 0x7FFF_FFFF

# A file request's whole header (framing.py's request layout) in the fewest fields: the identifier
# and header size as one string, reserve 1 and the division as one, reserve 2 with the command,
# instance and attribute (all 0 on the file port, §9) as one: a transfer packs one per datagram.
_FILE_HEADER = struct.Struct("<6sH2sBBI13sB2x")
_HEAD = IDENTIFIER + HEADER_SIZE.to_bytes(2, "little")
_RESERVE_DIVISION = bytes((RESERVE_1, Division.FILE))
_RESERVE_ZEROS = RESERVE_2 + bytes(5)
# A plain ASCII name, which check_file_name accepts with one match (every file of a backup is
# checked): letters, digits, '_' and '-', dots only between them (no "..", none at the end).
# Anything else goes through the full check.
_plain_name = re.compile(r"[0-9A-Za-z_-]+(?:\.[0-9A-Za-z_-]+)*").fullmatch
# Encodings that write those characters as ASCII (check_encoding's names): such a name is its
# UTF-8 bytes, encoded without a codec lookup.
_ASCII_NAMES = frozenset(("cp932", "shift_jis", "euc_jp", "ascii", "utf-8", "iso8859-1", "cp1252"))
_BAD_NAME = re.compile(r"[\x00-\x1f\x7f/\\:*?\"<>|\ufffd]")
_BAD_PATTERN = re.compile(r"[\x00-\x1f\x7f/\\:\"<>|\ufffd]")
# Characters that look like a folder separator or a dot but are not: "..\u2215x" or "JOB\u2024JBI"
# would read as a path or an extension to the operator while being something else to the controller.
_LOOK_ALIKES = re.compile("[\u2024\u2025\u2026\ufe52\uff0e\u2215\u2044\u2216\u29f5\u29f8\u29f9"
                          "\ufe68\uff0f\uff3c]")


def _refused_character(name: str, bad: "re.Pattern[str]") -> str | None:
    """The first character a file name or pattern cannot have: a path or wildcard character, a
    control, bidi, zero-width or separator character (text.py), or a separator look-alike."""
    found = bad.search(name)
    if found is None and name.isascii():
        return None  # the look-alikes and text.py's unsafe set are non-ASCII but C0 and DEL (in bad)
    found = found or _LOOK_ALIKES.search(name)
    return found.group() if found else unsafe_character(name)


def check_file_name(name: str) -> str:
    """Refuse a file name that could escape a folder or confuse a terminal, whoever it came from.

    Used for names we send and for names the controller lists: no path separators or look-alikes of
    them, no "..", no NUL, control (C0, C1), bidi, zero-width or separator characters, no wildcard,
    at most 36 characters.
    """
    if type(name) is str and len(name) <= MAX_NAME and _plain_name(name):
        return name
    if not isinstance(name, str) or not name:
        raise InvalidRequest("a file name must not be empty")
    if len(name) > MAX_NAME:
        raise InvalidRequest(f"file name of {len(name)} characters is longer than {MAX_NAME}")
    bad = _refused_character(name, _BAD_NAME)
    if bad:
        raise InvalidRequest(f"file name {name!r} contains {bad!r}, which a file name cannot have")
    if name in (".", "..") or ".." in name or name != name.strip() or name.endswith("."):
        raise InvalidRequest(f"file name {name!r} is not a plain file name")
    return name


def check_pattern(pattern: str) -> str:
    """A file-list pattern such as ``*.JBI``; the same rules as names but wildcards allowed."""
    if not pattern:
        raise InvalidRequest("give a pattern such as *.JBI (some controllers refuse an empty one)")
    if len(pattern) > MAX_NAME:
        raise InvalidRequest("pattern is too long")
    bad = _refused_character(pattern, _BAD_PATTERN)
    if bad or ".." in pattern:
        raise InvalidRequest(f"pattern {pattern!r} is not a plain file pattern")
    return pattern


def file_name_bytes(name: str, encoding: str = DEFAULT_ENCODING) -> bytes:
    """``encode_name`` for a file name: a plain ASCII name in an ASCII-compatible encoding is
    checked by one match and encoded without a codec lookup (once per file of a transfer)."""
    if type(name) is str and len(name) <= MAX_NAME and encoding in _ASCII_NAMES and _plain_name(name):
        return name.encode()
    return encode_name(name, encoding)


def encode_name(name: str, encoding: str = DEFAULT_ENCODING, *, pattern: bool = False) -> bytes:
    """The name as the request's data part: pendant encoding, no trailing NUL (a NUL gives E49D, §9)."""
    (check_pattern if pattern else check_file_name)(name)
    try:
        return name.encode(check_encoding(encoding))
    except UnicodeEncodeError:
        raise InvalidRequest(f"{name!r} cannot be written in the controller's encoding ({encoding})") from None


# --------------------------------------------------------------------------- client packets (request layout)

def file_request(service: Service, request_id: int, data: bytes) -> bytes:
    """The opening request of a transfer: ACK 0, block 0, the name or pattern as data."""
    if (type(request_id) is int and 0 <= request_id <= 0xFF and 0 <= service <= 0xFF
            and type(data) is bytes and len(data) <= MAX_DATA):
        # One per file of every transfer: packed directly, as file_ack (same bytes).
        return _FILE_HEADER.pack(_HEAD, len(data), _RESERVE_DIVISION, 0, request_id, 0, _RESERVE_ZEROS,
                                 service) + data
    return RequestPacket(Division.FILE, request_id, 0, 0, 0, service, data).encode()


def file_ack(service: Service, request_id: int, block: int) -> bytes:
    """The client's ACK of a controller data block: ACK 1, the same block number, no data."""
    if type(request_id) is int and 0 <= request_id <= 0xFF and 0 <= service <= 0xFF:
        # Sent once per block of every download: packed directly (same bytes, bench/codec.py).
        return _FILE_HEADER.pack(_HEAD, 0, _RESERVE_DIVISION, 1, request_id, block, _RESERVE_ZEROS, service)
    return RequestPacket(Division.FILE, request_id, 0, 0, 0, service, b"", ack=1, block=block).encode()


def file_data(service: Service, request_id: int, block: int, chunk: bytes, last: bool) -> bytes:
    """A client data block of a load (upload): ACK 1, block n (bit 31 on the last)."""
    number = block | LAST_BLOCK if last else block
    if (type(request_id) is int and 0 <= request_id <= 0xFF and 0 <= service <= 0xFF
            and 0 <= number <= 0xFFFF_FFFF and type(chunk) is bytes and len(chunk) <= MAX_DATA):
        # One per block of every upload: packed directly, as file_ack (same bytes).
        return _FILE_HEADER.pack(_HEAD, len(chunk), _RESERVE_DIVISION, 1, request_id, number,
                                 _RESERVE_ZEROS, service) + chunk
    return RequestPacket(Division.FILE, request_id, 0, 0, 0, service, chunk, ack=1, block=number).encode()


# --------------------------------------------------------------------------- controller packets (answer layout)

# One block's answer recognised by one unpack and one comparison (client/oneblock.py on the
# blocking driver, client/followed.py in the asyncio follow): the fields decode_answer and
# Port._sort check, reserve 1, reserve 2 and the padding skipped as decode_answer skips them.
# ANSWER_FIELDS.unpack_from(datagram) == (ANSWER_HEAD, data size, ANSWER_IDS[request id], block,
# SAVED or LOADED): identifier and header size; data size; division, ACK and request id; block
# number; service, status 0 and no added status. tests/test_oneblock.py checks it against
# decode_answer and Port._sort.
ANSWER_FIELDS = struct.Struct("<6sHx3sI8x3s")
ANSWER_HEAD = _HEAD
ANSWER_IDS = tuple(bytes((Division.FILE, 1, request_id)) for request_id in range(256))
SAVED = bytes((Service.FILE_SAVE | 0x80, 0, 0))
LOADED = bytes((Service.FILE_LOAD | 0x80, 0, 0))
ONLY_BLOCK = LAST_BLOCK | 1  # the first block, and the last
LONGEST_ANSWER = HEADER_SIZE + MAX_DATA


def controller_data(service: Service, request_id: int, block: int, chunk: bytes) -> bytes:
    """A controller data block of a list or save; ``block`` already carries bit 31 when last."""
    return AnswerPacket(Division.FILE, request_id, service | 0x80, data=chunk, block=block).encode()


def controller_ack(service: Service, request_id: int, block: int) -> bytes:
    """The controller's ACK: of a load request (block 0, no bit 31) or of a client data block (same number)."""
    return AnswerPacket(Division.FILE, request_id, service | 0x80, block=block).encode()


def controller_error(service: Service, request_id: int, code: int, status: int = 0x1F) -> bytes:
    """An error answer: status 0x1F with one added-status word, block 0x8000_0000, no data."""
    return AnswerPacket(Division.FILE, request_id, service | 0x80, status, (code,) if code else ()).encode()


def split_blocks(data: bytes, size: int = MAX_DATA) -> list[tuple[int, bytes]]:
    """(block number, chunk) pairs for ``data``; the last number carries bit 31. Empty data is one empty block."""
    if not 1 <= size <= MAX_DATA:
        raise ValueError(f"block size must be 1..{MAX_DATA}")
    chunks = [data[i:i + size] for i in range(0, len(data), size)] or [b""]
    return [(n | LAST_BLOCK if n == len(chunks) else n, chunk) for n, chunk in enumerate(chunks, start=1)]


def block_number(block: int) -> int:
    return block & BLOCK_MASK


def parse_file_list(data: bytes, encoding: str = DEFAULT_ENCODING) -> list[str]:
    """Names from a reassembled file list: CR LF separated; undecodable bytes become U+FFFD (refused later)."""
    encoding = check_encoding(encoding)
    return [raw.decode(encoding, errors="replace") for raw in data.split(b"\r\n") if raw]


def build_file_list(names: list[bytes]) -> bytes:
    """The data a controller sends for a file list: every name followed by CR LF (§9.4)."""
    return b"".join(name + b"\r\n" for name in names)
