"""A file of one block begun inside the file port's follow (the app's transfers): the good case
read in the task as one plain function, anything else handed to the general transfer (blocks.py)
in the state it has reached.

A job file of up to 479 bytes is one block (PROTOCOL.md §9.3): a download is the request, the
controller's only block and our ACK; an upload the request, its answer, our only block and its
ACK. On the asyncio client the next small file is begun by the task that the file port's follow
resumed (``transport.Port._follow``), or by a task that begins a follow itself
(``Port.follow_in_task``: no follow under way), with the socket blocking for the follow's short
wait; the general path then still paid, per file, a transfer object and its Waiter, ``begin``/``end``, the
answer's decoding and sorting (``decode_answer``, ``Port._sort``) and the transfer's handler per
datagram (bench/RESULTS.md, issue 14: the app's small uploads). Here each expected answer is
read with one ``recvfrom`` (``Port.read_followed``: the follow's wait and budget, as
``follow_now``) and recognised by one comparison of every field ``decode_answer`` and ``_sort``
check (source address, identifier, header size, data size, ACK, division, request id, block,
service, status, added-status size), as the blocking driver's ``oneblock.py`` does. Whatever
else comes (another block, a refusal, an undefined status, a stray, a malformed datagram,
nothing within the follow's wait, the follow's budget spent) is sorted by ``Port._sort`` as
always and taken from there by the ``Download`` or ``Upload`` the general path would have had at
that point, which the caller then begins and awaits: its repeats, stall limit, size limit,
late-duplicate counting, cancel and OUTCOME UNKNOWN words are the ones every transfer has.

Nothing here awaits: no other task, no key binding and no timer runs in between, so Esc and a
cancel still come between files, and HOLD and the screen wait no longer than the follow's budget.
"""

from __future__ import annotations

import logging
import time
from typing import TYPE_CHECKING, Any

from hses_tui.protocol import Service, file_ack, file_request
from hses_tui.protocol.files import (ANSWER_FIELDS, ANSWER_HEAD, ANSWER_IDS, LOADED, LONGEST_ANSWER,
                                     ONLY_BLOCK, SAVED)
from hses_tui.protocol.framing import HEADER_SIZE, LAST_BLOCK, MAX_DATA

from .blocks import Download, Upload

if TYPE_CHECKING:
    from .client import HSESClient
    from .transport import Exchange

__all__ = ["read", "load"]

log = logging.getLogger("hses_tui.client.blocks")  # the transfers' own log (Upload.on_answer's)
_INFO = logging.INFO
_SAVE = Service.FILE_SAVE
_LOAD = Service.FILE_LOAD
_monotonic = time.monotonic
# One block's answers recognised by one comparison (protocol/files.py ANSWER_FIELDS).
_KEY, _HEAD, _IDS = ANSWER_FIELDS, ANSWER_HEAD, ANSWER_IDS
_SAVED, _LOADED, _ONLY, _LONGEST = SAVED, LOADED, ONLY_BLOCK, LONGEST_ANSWER
# The ACK of a save's only block, by request id (at most 255, packed once each by the codec).
_ONLY_ACKS: dict[int, bytes] = {}


def read(client: "HSESClient", exchange: "Exchange", payload: bytes, label: str,
         progress: Any) -> "bytes | Download":
    """A file save (``payload``: the name's bytes) inside the follow: the file's content, or the
    ``Download`` to begin and await from here (the request sent; an answer that was not the
    only block, if one came, already given to it)."""
    port = exchange.channel
    request_id = exchange.request_id
    port.send(file_request(_SAVE, request_id, payload))
    sent_at = _monotonic()
    found = port.read_followed()
    if found is not None:
        data, source = found
        size = len(data) - HEADER_SIZE
        if (source == port.remote and 0 <= size <= MAX_DATA
                and _KEY.unpack_from(data) == (_HEAD, size, _IDS[request_id], _ONLY, _SAVED)
                and size <= client.config.max_download_size):
            ack = _ONLY_ACKS.get(request_id) or _only_ack(request_id)
            port.send(ack)  # the controller waits for it
            client.stats.answered += 1
            content = data[HEADER_SIZE:]
            if progress:
                progress(size, size)
            return content
        found = port._sort(data, source)
    transfer = Download(client, exchange, _SAVE, label, progress)
    transfer.last_send = sent_at
    if found:
        _deliver(transfer, found)
    return transfer


def load(client: "HSESClient", exchange: "Exchange", label: str, request: bytes, block: bytes,
         size: int, progress: Any) -> "Upload | None":
    """A one-block load inside the follow, ``request`` already sent and ``block`` the only data
    block: None once its ACK came, or the ``Upload`` to begin and await from here (the request's
    answer awaited, or once the block has left, its ACK)."""
    port = exchange.channel
    sent_at = _monotonic()
    ids = _IDS[exchange.request_id]
    found = port.read_followed()
    sent = False
    if found is not None:
        answer, source = found
        # The request's answer is block 0 by §9.2; bit 31 set is seen too (issue 9).
        if (source == port.remote and len(answer) == HEADER_SIZE
                and _KEY.unpack_from(answer) in ((_HEAD, 0, ids, 0, _LOADED),
                                                 (_HEAD, 0, ids, LAST_BLOCK, _LOADED))):
            port.send(block)  # the controller waits for it
            sent_at = _monotonic()
            sent = True
            client.stats.answered += 1
            if log.isEnabledFor(_INFO):  # as Upload.on_answer says it
                log.info("%s: the load request was answered with block 0x%08X", label,
                         _KEY.unpack_from(answer)[3])
            found = port.read_followed()
            if found is not None:
                answer, source = found
                if (source == port.remote and len(answer) == HEADER_SIZE
                        and _KEY.unpack_from(answer) == (_HEAD, 0, ids, _ONLY, _LOADED)):
                    client.stats.answered += 1
                    if progress:
                        progress(size, size)
                    return None
                found = port._sort(answer, source)
        else:
            found = port._sort(answer, source)
    transfer = Upload(client, exchange, label, [0, _ONLY], [request, block], size, progress)
    transfer.last_send = sent_at
    if sent:  # where the general path is once the only block has left: its ACK awaited
        transfer.index = 1
        transfer.last_progress = sent_at
    if found:
        _deliver(transfer, found)
    return transfer


def _deliver(transfer: Any, found: Any) -> None:
    """A datagram sorted by ``Port._sort`` given to whom it belongs (``Port._dispatch``'s way)."""
    if found[0] is transfer.exchange:
        transfer._on_answer(found[1])
    else:
        found[0]._deliver(found[1], True)


def _only_ack(request_id: int) -> bytes:
    ack = _ONLY_ACKS[request_id] = file_ack(_SAVE, request_id, _ONLY)
    return ack

