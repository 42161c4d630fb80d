"""A file of one block (every small job file) on the blocking driver: the good case as one plain
function, anything else handed to the general transfer (blocks.py) in the state it has reached.

A job file of up to 479 bytes is one block (PROTOCOL.md §9.3): a download is the request, the
controller's only block and our ACK; an upload the request, its answer, our only block and its
ACK. Through the general path each file paid a transfer object, its Waiter, the answer's decoding
and sorting (``decode_answer``, ``Port._sort``) and the driver's layers per datagram: about 1.25x
yrcom's CPU per small file (bench/RESULTS.md, issue 14). Here each expected answer is read with
one ``recvfrom`` (``_BlockingPort.read_once``) and recognised by one comparison of every field
``decode_answer`` and ``_sort`` check (source address, identifier, header size, data size, ACK,
division, request id, block, service, status, added-status size). Whatever else comes (another
block, a refusal, an undefined status, a stray, a malformed datagram, nothing within
``file_timeout``, a signal) is sorted by ``Port._sort`` as always and taken from there by the
``Download`` or ``Upload`` that the general path would have had at that point: its repeats, stall
limit, size limit, late-duplicate counting, interruption and OUTCOME UNKNOWN words are the ones
every transfer has. Only without a progress callback (the CLI's backup and scripts; ``files
get/put`` show a bar and take the general path); an IPv6 source address (four fields, where the
controller's address has two) always takes the general path, whose ``_sort`` compares two.
"""

from __future__ import annotations

import logging
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hses_tui.protocol import Service, UnknownStatus
from hses_tui.protocol.files import (ANSWER_FIELDS, ANSWER_HEAD, ANSWER_IDS, LOADED, LONGEST_ANSWER,
                                     ONLY_BLOCK, SAVED, file_ack, file_data, file_name_bytes,
                                     file_request)
from hses_tui.protocol.framing import HEADER_SIZE, LAST_BLOCK, MAX_DATA

from . import blocks
from .blocks import Download, NothingArrived, Upload
from .errors import TransferError
from .files import (_download_target, _no_answer, _unreachable, load_now, upload_source,
                    write_atomically)

if TYPE_CHECKING:
    from .client import HSESClient

__all__ = ["read_file", "download", "upload"]

_SAVE = Service.FILE_SAVE
_LOAD = Service.FILE_LOAD
_monotonic = time.monotonic
# One block's answers recognised by one comparison (protocol/files.py ANSWER_FIELDS).
_KEY, _HEAD, _IDS = ANSWER_FIELDS, ANSWER_HEAD, ANSWER_IDS
_SAVED, _LOADED, _ONLY, _LONGEST = SAVED, LOADED, ONLY_BLOCK, LONGEST_ANSWER


def read_file(client: "HSESClient", name: str) -> bytes:
    """``files.read_file_now`` without a progress callback: the same outcome, errors and counts."""
    config = client.config
    payload = file_name_bytes(name, config.encoding)  # the name checked: nothing sent otherwise
    channel = client._file_channel()
    stats = client.stats
    attempts = 1 + config.retries
    timeout = config.file_timeout
    for attempt in range(attempts):
        if attempt:
            stats.retries += 1
        exchange = channel.try_open_exchange(_SAVE) or channel.open_now(_SAVE)
        timed_out = False
        transfer = None
        try:
            try:
                port = exchange.channel
                request_id = exchange.request_id
                port.send(file_request(_SAVE, request_id, payload))
                sent_at = _monotonic()
                interrupt = channel.interrupt
                if interrupt is not None:
                    interrupt()  # may raise: the CLI's deferred Ctrl-C
                found = port.read_once(timeout, sent_at)
                if found is not None:
                    data, source = found
                    if (source == port.remote and HEADER_SIZE <= len(data) <= _LONGEST
                            and _KEY.unpack_from(data) == (_HEAD, len(data) - HEADER_SIZE,
                                                           _IDS[request_id], _ONLY, _SAVED)
                            and len(data) - HEADER_SIZE <= config.max_download_size):
                        port.send(file_ack(_SAVE, request_id, _ONLY))  # the controller waits for it
                        stats.answered += 1
                        return data[HEADER_SIZE:]
                    found = port._sort(data, source)
                # Anything else: the general transfer, as it stands after the request.
                transfer = Download(client, exchange, _SAVE, f"download {name}", None)
                transfer.last_send = sent_at
                return _go_on(transfer, found)
            except NothingArrived:
                timed_out = True  # nothing came: again with a new id (a save only reads)
            except KeyboardInterrupt as stop:
                timed_out = True  # blocks for this id may still come: retire it (quarantine)
                if stop.args or transfer is not None:  # said already (run_now)
                    raise
                raise type(stop)(Download(client, exchange, _SAVE, f"download {name}", None)
                                 .cancelled("interrupted")) from None
            except (TransferError, UnknownStatus):
                timed_out = True
                raise
            except OSError as exc:
                raise _unreachable(client, f"download {name}", exc) from None
        finally:
            exchange.close(timed_out=timed_out)
    raise _no_answer(client, f"download {name}", attempts, None)


def download(client: "HSESClient", name: str, dest: Path, overwrite: bool) -> Path:
    """``files.download_now`` without a progress callback."""
    target = _download_target(name, dest, overwrite)
    data = read_file(client, name)
    write_atomically(target, data, overwrite=overwrite)
    return target


def upload(client: "HSESClient", path: Path, name: str | None) -> str:
    """``files.upload_now`` without a progress callback (the write already permitted): the same
    outcome, errors and counts; a file of more than one block goes there."""
    name, data, name_bytes = upload_source(client, path, name)
    if len(data) > MAX_DATA:  # more than one block: the general path, with the source read
        return load_now(client, name, data, name_bytes, None)
    config = client.config
    channel = client._file_channel()
    stats = client.stats
    timeout = config.file_timeout
    exchange = channel.try_open_exchange(_LOAD) or channel.open_now(_LOAD)
    timed_out = False
    transfer = None
    request = block = b""
    sent_at = 0.0
    sent: list[float] = []  # when the only block left (noted in _send_block, a safe point)
    try:
        try:
            port = exchange.channel
            request_id = exchange.request_id
            request = file_request(_LOAD, request_id, name_bytes)
            port.send(request)
            sent_at = _monotonic()
            block = file_data(_LOAD, request_id, 1, data, True)  # while the controller answers
            ids = _IDS[request_id]
            interrupt = channel.interrupt
            if interrupt is not None:
                interrupt()
            found = port.read_once(timeout, sent_at)
            if found is not None:
                answer, source = found
                # The request's answer is block 0 by §9.2; bit 31 set is seen too (issue 9).
                if (source == port.remote and len(answer) == HEADER_SIZE
                        and _KEY.unpack_from(answer) in ((_HEAD, 0, ids, 0, _LOADED),
                                                         (_HEAD, 0, ids, LAST_BLOCK, _LOADED))):
                    stats.answered += 1
                    _send_block(port, block, sent)
                    if blocks.log.isEnabledFor(logging.INFO):  # as Upload.on_answer says it
                        blocks.log.info("upload %s: the load request was answered with block "
                                        "0x%08X", name, _KEY.unpack_from(answer)[3])
                    if interrupt is not None:
                        interrupt()
                    found = port.read_once(timeout, sent[0])
                    if found is not None:
                        answer, source = found
                        if (source == port.remote and len(answer) == HEADER_SIZE
                                and _KEY.unpack_from(answer) == (_HEAD, 0, ids, _ONLY, _LOADED)):
                            stats.answered += 1
                            return name
                        found = port._sort(answer, source)
                else:
                    found = port._sort(answer, source)
            # Anything else: the general transfer, as it stands (the request's answer awaited,
            # or the only block's ACK).
            transfer = _upload_at(client, exchange, name, request, block, len(data), sent, sent_at)
            _go_on(transfer, found)
            return name
        except KeyboardInterrupt as stop:
            timed_out = True  # ACKs for this id may still come: retire it (quarantine)
            if stop.args or transfer is not None:  # said already (run_now)
                raise
            raise type(stop)(_upload_at(client, exchange, name, request, block, len(data), sent,
                                        sent_at).cancelled("interrupted")) from None
        except TransferError:
            timed_out = True
            raise
        except OSError as exc:
            raise _unreachable(client, f"upload {name}", exc) from None
    finally:
        exchange.close(timed_out=timed_out)


def _send_block(port: Any, block: bytes, sent: list[float]) -> None:
    """Send the only block and note that it left, in one step that a Ctrl-C cannot split (a safe
    point of cli/interrupts.py): an upload interrupted after it says OUTCOME UNKNOWN."""
    port.send(block)
    sent.append(_monotonic())


def _upload_at(client: "HSESClient", exchange: Any, name: str, request: bytes, block: bytes,
               size: int, sent: list[float], sent_at: float) -> Upload:
    """The Upload the general path has at this point: the request's answer awaited, or (once the
    only block has left) its ACK."""
    transfer = Upload(client, exchange, f"upload {name}", [0, _ONLY], [request, block], size, None)
    if sent:
        transfer.index = 1
        transfer.last_send = transfer.last_progress = sent[0]
    else:
        transfer.last_send = sent_at
    return transfer


def _go_on(transfer: Any, found: Any) -> Any:
    """The general transfer from here: the answer already sorted (``found``: ``Port._sort``'s
    pair, or None) given to whom it belongs, then its port read until the outcome (``run_now``)."""
    if found:
        if found[0] is transfer.exchange:
            transfer._on_answer(found[1])
        else:
            found[0]._deliver(found[1])
    else:  # nothing (in time), or a stray: the progress check, if it is due (a repeat, the end)
        transfer._look(_monotonic())
    return transfer.run_now()
