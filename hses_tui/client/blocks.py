"""Lock-step block transfers on the file port (PROTOCOL.md §9.3), driven from the socket callback.

Each block is answered (ACKed, or followed by the next data block) the moment it arrives, inside
the datagram callback, before any bookkeeping, instead of waking a coroutine per block, and the
caller, awaiting the outcome, is resumed in the callback that brings the last one (waiter.py).
While a transfer runs on a loop, its port's reader callback waits briefly for the next block
itself (``transport.Port._follow``, bounded): a fast controller's blocks come in a few
callbacks, not one pass of the event loop each, and the next small file, begun by the task that
callback resumed, reads its own answers within the same bound (``Port.follow_now``). On the
blocking driver the transfer reads its port itself (``run_now``). The rules below are the same
on both.

The file port counts in ``client.stats`` but does not move the link state (ONLINE / TIMING OUT
/ OFFLINE): that describes the robot port the monitor polls; a silent file port alone must not
make the status bar say the controller is offline.

Recovery (§10 leaves it to the client): one timer watches for progress. When a block or ACK
does not come within ``file_timeout``, a download repeats its last ACK and an upload its last data
block, up to ``block_retries`` times; then the transfer fails with TransferError.

Bounds (issue 9): a download or list stops at its size limit (TransferTooLarge; the block past it
is not ACKed, so a lock-step controller sends nothing more), and any transfer ends after
``transfer_stall`` seconds without progress, whatever repeats are left. ``cancel`` ends one from
a callback (TransferCancelled); cancelling the awaiting task ends it the same way.
"""

from __future__ import annotations

import logging
import math
import struct
import time
from typing import TYPE_CHECKING, Any, Callable

from hses_tui.protocol import LAST_BLOCK, AnswerPacket, ControllerError, Service, UnknownStatus, file_ack
from hses_tui.protocol.framing import ANSWER_STATUSES, HEADER_SIZE

from ._aio import asyncio
from .errors import RepeatedBlockRefused, TransferCancelled, TransferError, TransferTooLarge, known_model
from .waiter import Waiter

if TYPE_CHECKING:
    from .client import HSESClient
    from .transport import Exchange

__all__ = ["Download", "Upload", "NothingArrived"]

Progress = Callable[[int, "int | None"], None]
log = logging.getLogger(__name__)
OUT_OF_SEQUENCE = 0xE4A1  # §3.2: a block number the controller did not expect
_BLOCK_MASK = ~LAST_BLOCK
# An ACK is one header in which only the block number (bytes 12-15, §9.3) changes: packed from the
# transfer's own first ACK, cut around that field.
_ACK_OF = struct.Struct("<12sI16s")
_monotonic = time.monotonic
_FILE_LIST = Service.FILE_LIST
# A download's ACK without its block number: (head, tail) by (service, request id), packed once
# by the codec (file_ack) the first time a transfer has that pair (at most 2 x 255 entries).
_ACK_PARTS: dict[tuple[int, int], tuple[bytes, bytes]] = {}


def _ack_parts(service: int, request_id: int) -> tuple[bytes, bytes]:
    ack = file_ack(service, request_id, 0)
    parts = _ACK_PARTS[service, request_id] = ack[:12], ack[16:]
    return parts


class NothingArrived(Exception):
    """No first block came at all: the caller may start a read again with a new request id."""


class _Transfer:
    """Common part: the outcome future, the progress timer and the repeat counter.

    The cost per block is what a lock-step transfer adds to the controller's pace (benchmark 4):
    one clock reading per block, no timer of its own on a loop (its port's watch timer looks at
    whichever transfer is under way: ``transport.Port.watch``; ``_check`` re-arms itself
    from the times the blocks leave), nothing allocated but the ACK or the chunk."""

    __slots__ = ("client", "stats", "exchange", "label", "progress", "loop", "outcome", "timeout",
                 "block_retries", "stall", "repeats", "last_send", "last_progress", "_watched",
                 "_look_at", "_send")

    def __init__(self, client: "HSESClient", exchange: "Exchange", label: str,
                 progress: Progress | None) -> None:
        config = client.config
        port = exchange.channel
        self.client = client
        self.stats = client.stats
        self.exchange = exchange
        self.label = label
        self.progress = progress
        self.loop = loop = port.loop  # the running loop (the blocking driver: its clock)
        # Resolved from the socket callback, which then resumes the caller at once (waiter.py).
        self.outcome = Waiter(loop)
        self.timeout = config.file_timeout
        self.block_retries = config.block_retries
        self.stall = config.transfer_stall
        self.repeats = 0
        self.last_send = self.last_progress = _monotonic()
        self._watched = False  # on a loop: its port's watch timer looks at it
        self._look_at = math.inf  # the blocking driver's next progress check (_run_blocking)
        self._send = port.send  # once per block: skip the Exchange hop
        exchange.handler = self._on_answer
        exchange.on_abort = self.fail

    def begin(self) -> Waiter:
        """On a loop: make this the transfer under way (followed from its port's reader callback,
        ``transport.Port._follow``; looked at by its port's timer, ``Port.watch``) and return
        its outcome, which the caller's own coroutine awaits, with ``end`` in a ``finally``: no
        coroutine of the transfer's own (a small job file is one block and pays every coroutine
        layer per round trip: bench 4). The opening request has been sent. Begun inside the
        port's follow (the task resumed by it), the answers are read at once, in the task, for
        what is left of the follow's budget (``Port.follow_now``): a small file is then done
        before this returns, and the outcome need not be awaited. A cancelled task raises
        ``interrupted``'s error."""
        self.client._transfer = self
        port = self.exchange.channel
        port.follow = self
        self._watched = True
        if port._follow_end:
            port.follow_now(self)
            if self.outcome._state:  # done in the follow: nothing to watch
                return self.outcome
        port.watch(self.timeout)  # progress checks: the port's timer, armed if need be
        return self.outcome

    def end(self) -> None:
        """The transfer is over (or its task cancelled): nothing follows or watches it any more;
        the caller closes the exchange next."""
        self._watched = False
        exchange = self.exchange
        exchange.handler = None
        exchange.on_abort = None
        port = exchange.channel
        if port.follow is self:
            port.follow = None
        client = self.client
        if client._transfer is self:
            client._transfer = None

    def interrupted(self, cancel: BaseException) -> BaseException:
        """What the awaiting task raises when cancelled: a CancelledError whose argument is the
        TransferCancelled that says what became of the transfer (the CLI prints it)."""
        if cancel.args:
            return cancel
        return asyncio.CancelledError(self.cancelled("interrupted"))

    def run_now(self) -> Any:
        """The transfer on the blocking driver's port, as a plain function (no coroutine per
        transfer): the opening request has been sent; read the port until the outcome."""
        client = self.client
        client._transfer = self
        try:
            return self._run_blocking(self.exchange.channel)
        finally:
            exchange = self.exchange
            exchange.handler = None
            exchange.on_abort = None
            if client._transfer is self:
                client._transfer = None

    def _run_blocking(self, port: Any) -> Any:
        """On a blocking port: read it until the outcome, and look at the progress whenever the
        time for it comes (what the timer does on a loop, as the reads' deadline): no timer
        object, no wake-up through a waiting coroutine, per block one comparison. The port's
        ``receive_one`` inlined (its interrupt, ``_next``: every datagram sorted by
        ``Port._sort``), our own answers handed to ``_on_answer`` without the exchange's hop."""
        outcome = self.outcome
        exchange = self.exchange
        on_answer = self._on_answer
        next_datagram = port._next
        owner = port.owner
        self._look_at = _monotonic() + self.timeout
        try:
            while not outcome.done():
                interrupt = owner.interrupt
                if interrupt is not None:
                    interrupt()  # may raise: the transfer ends there (the CLI's deferred Ctrl-C)
                found = next_datagram(self._look_at)
                if found:
                    if found[0] is exchange:
                        on_answer(found[1])  # exchange.handler, set in __init__
                    else:
                        found[0]._deliver(found[1])
                elif found is False:  # nothing came by then
                    self._look_at = self._look(_monotonic())
        except KeyboardInterrupt as stop:
            # Ctrl-C / SIGTERM in the read: say what became of the transfer, as the asyncio
            # client's CancelledError does (the CLI prints it).
            if stop.args or outcome.done():
                raise
            raise type(stop)(self.cancelled("interrupted")) from None
        return outcome.result()

    def cancel(self, reason: str) -> bool:
        """End the transfer now with TransferCancelled; False if it had already ended (or its
        last block is in: a progress callback may cancel on the last block, too late)."""
        if self.outcome.done() or self.complete():
            return False
        self.fail(self.cancelled(reason))
        return True

    def send(self, datagram: bytes) -> None:
        self._send(datagram)
        self.last_send = _monotonic()

    # -- outcome --------------------------------------------------------------------------------
    def finish(self, result: Any) -> None:
        if not self.outcome.done():
            self.outcome.set_result(result, now=True)

    def fail(self, error: BaseException) -> None:
        if not self.outcome.done():
            self.outcome.set_exception(error)

    # -- the socket side ------------------------------------------------------------------------
    def _on_answer(self, answer: AnswerPacket) -> None:
        if self.outcome._state:  # done (the Waiter's state: no call per answer)
            self.stats.discarded_duplicate += 1
            return
        try:
            if answer.status:  # not answer.ok
                self.stats.answered += 1
                # An undefined status is heard, but is neither done nor refused (§3.1, issue 9).
                self.fail(self.refused(answer) if answer.status in ANSWER_STATUSES
                          else self.unknown_status(answer.status))
                return
            self.on_answer(answer)
        except Exception as error:  # a progress callback or a socket error: end the transfer
            self.fail(error)

    def progressed(self) -> None:
        self.stats.answered += 1
        self.last_progress = _monotonic()
        self.repeats = 0

    # -- the timer side -------------------------------------------------------------------------
    def _reschedule(self) -> None:
        """The first block came: the next look is one block timeout from now."""
        self._look_at = _monotonic() + self.timeout
        if self._watched:
            self.exchange.channel.watch(self.timeout)

    def _look(self, now: float) -> float:
        """The progress check: nothing for ``file_timeout`` repeats the last datagram (up to
        ``block_retries`` times, ``stalled``), no progress for ``transfer_stall`` ends the
        transfer. Returns when to look next (after the end: never)."""
        idle = now - max(self.last_progress, self.last_send)
        if idle < self.timeout:
            return now + self.timeout - idle
        self.stats.timeouts += 1
        if self.under_way() and now - self.last_progress >= max(self.stall, self.timeout):
            self.fail(self.stalled_for(now - self.last_progress))
            return math.inf
        try:
            repeat = self.stalled()
        except BaseException as error:
            self.fail(error)
            return math.inf
        if repeat is not None:
            self.repeats += 1
            self.stats.retries += 1
            try:
                self.send(repeat)
            except OSError as error:
                self.fail(error)
                return math.inf
        return now + self.timeout

    # -- per direction --------------------------------------------------------------------------
    def complete(self) -> bool:
        """Everything is in: the outcome is about to be set."""
        return False

    def under_way(self) -> bool:
        """Whether the stall deadline applies yet (not while a download waits for its first block:
        that wait has its own end, NothingArrived, and a CMOS backup's may be minutes)."""
        return True

    def refused(self, answer: AnswerPacket) -> Exception:
        return ControllerError(answer.status, answer.added_status, self.label, known_model(self.client))

    def unknown_status(self, status: int) -> Exception:
        """An answer with a status byte §3.1 does not define: for a list or save (a read), a
        protocol error naming the byte; nothing was saved."""
        return UnknownStatus(f"{self.label}: answered with unknown status 0x{status:02X} (PROTOCOL.md "
                             "§3.1 does not define it). Nothing was saved.", status)

    def cancelled(self, reason: str) -> TransferCancelled:
        return TransferCancelled(f"{self.label}: {reason}. Nothing was saved.")

    def stalled_for(self, seconds: float) -> TransferError:
        return TransferError(f"{self.label}: no progress for {seconds:.0f} s (the transfer_stall "
                             "limit). Nothing was saved; try again.")

    def on_answer(self, answer: AnswerPacket) -> None:
        raise NotImplementedError

    def stalled(self) -> bytes | None:
        """The datagram to repeat, or raise to end the transfer."""
        raise NotImplementedError


class Download(_Transfer):
    """Controller -> PC (file list 0x32, file save 0x16): collect blocks 1..n, ACK each."""

    __slots__ = ("service", "limit", "limit_name", "what", "block_timeout", "chunks",
                 "done_bytes", "expected", "last_ack", "received_last", "_ack_head", "_ack_tail")

    def __init__(self, client: "HSESClient", exchange: "Exchange", service: Service, label: str,
                 progress: Progress | None, first_timeout: float | None = None) -> None:
        _Transfer.__init__(self, client, exchange, label, progress)
        self.service = service
        config = client.config
        if service == _FILE_LIST:
            self.limit, self.limit_name, self.what = config.max_list_size, "max_list_size", "list"
        else:
            self.limit, self.limit_name = config.max_download_size, "max_download_size"
            self.what = "file"
        # A batch backup is prepared before its first block comes (seconds to minutes, §9.5).
        self.block_timeout = self.timeout
        if first_timeout is not None:
            self.timeout = first_timeout
        self.chunks: list[bytes] = []
        self.done_bytes = 0
        self.expected = 1
        self.last_ack: bytes | None = None
        self.received_last = False
        request_id = exchange.request_id
        self._ack_head, self._ack_tail = (_ACK_PARTS.get((service, request_id))
                                          or _ack_parts(service, request_id))

    def complete(self) -> bool:
        return self.received_last

    def on_answer(self, answer: AnswerPacket) -> None:
        block = answer.block
        if block & _BLOCK_MASK != self.expected:
            self._out_of_turn(answer)
            return
        data = answer.data
        done = self.done_bytes + len(data)
        if done > self.limit:
            # Not ACKed: a lock-step controller sends nothing more, and memory stays at the limit.
            self.stats.answered += 1
            self.fail(TransferTooLarge(
                f"{self.label}: stopped after {self.done_bytes} bytes: the controller kept sending "
                f"past the {self.limit}-byte limit ({self.limit_name}) without a last block. "
                f"Nothing was saved. If the {self.what} really is that large, raise "
                f"{self.limit_name}."))
            return
        # The ACK first: the controller waits for it (lock-step), our bookkeeping need not.
        self.last_ack = ack = _ACK_OF.pack(self._ack_head, block, self._ack_tail)
        self._send(ack)
        self.last_send = self.last_progress = _monotonic()  # sent, and progress: one reading
        self.stats.answered += 1
        self.repeats = 0
        if self.timeout != self.block_timeout:  # the first block came: back to the block pace
            self.timeout = self.block_timeout
            self._reschedule()
        self.chunks.append(data)
        self.done_bytes = done
        if block & LAST_BLOCK:
            self.received_last = True
            if self.progress:
                self.progress(done, done)
            self.outcome.set_result(b"".join(self.chunks), now=True)  # pending: _on_answer
            return
        self.expected += 1
        if self.progress:
            self.progress(done, None)

    def _out_of_turn(self, answer: AnswerPacket) -> None:
        """A block other than the one expected: the bare single answer, a copy, or a gap."""
        number = answer.block & _BLOCK_MASK
        if number == 0 and answer.last and self.expected == 1:
            # A bare 0x8000_0000 single answer (moto-hses' mock does this): the whole result in
            # one packet, nothing to acknowledge.
            self.progressed()
            if self.progress:
                self.progress(len(answer.data), len(answer.data))
            self.finish(answer.data)
        elif number < self.expected:
            # A duplicate, or a resend after our ACK was lost. Not ACKed again: each extra ACK
            # makes the controller send the next block once more and the copies would multiply.
            self.stats.discarded_duplicate += 1
        else:
            self.stats.discarded_malformed += 1  # out of sequence: never leave a gap

    def under_way(self) -> bool:
        return self.last_ack is not None

    def stalled(self) -> bytes | None:
        if self.last_ack is None:
            raise NothingArrived()
        if self.repeats >= self.block_retries:
            raise TransferError(
                f"{self.label}: the controller stopped sending after {self.done_bytes} bytes "
                f"(block {self.expected} never came, {self.repeats} ACK repeats). Nothing was "
                "saved; try again.")
        return self.last_ack


class Upload(_Transfer):
    """PC -> controller (file load 0x15): the request, then data blocks, each ACKed (§9.3).

    ``blocks[i]`` is the block number the ACK of ``datagrams[i]`` must carry; ``datagrams[0]``
    is the request (its answer: block 0). Two flat lists: no object per block."""

    __slots__ = ("blocks", "datagrams", "index", "done_bytes", "total")

    def __init__(self, client: "HSESClient", exchange: "Exchange", label: str,
                 blocks: list[int], datagrams: list[bytes], total: int,
                 progress: Progress | None) -> None:
        _Transfer.__init__(self, client, exchange, label, progress)
        self.blocks = blocks
        self.datagrams = datagrams
        self.index = 0
        self.done_bytes = 0
        self.total = total

    def on_answer(self, answer: AnswerPacket) -> None:
        index = self.index
        block = answer.block
        # blocks[0] is 0: the load request's answer is block 0 by §9.2, but bit 31 set is seen
        # too (issue 9); anything else not the block sent is the ACK of an earlier one, repeated.
        if block != self.blocks[index] and (index or block != LAST_BLOCK):
            self.stats.discarded_duplicate += 1
            return
        datagrams = self.datagrams
        following = index + 1
        if following < len(datagrams):
            self._send(datagrams[following])  # the next block first: the controller waits for it
        self.last_send = self.last_progress = _monotonic()
        self.stats.answered += 1
        self.repeats = 0
        self.index = following  # before the callback: a cancel from it must see where we are
        if not index:  # said after the next block left: the controller is waiting for it
            if log.isEnabledFor(logging.INFO):  # one call, not two, when it is not logged
                log.info("%s: the load request was answered with block 0x%08X", self.label, block)
        else:
            self.done_bytes += len(datagrams[index]) - HEADER_SIZE
            if self.progress:
                self.progress(self.done_bytes, self.total)
        if following == len(datagrams):
            self.outcome.set_result(None, now=True)  # pending: _on_answer looked

    def complete(self) -> bool:
        return self.index == len(self.datagrams)

    @property
    def last_block_sent(self) -> bool:
        return self.index == len(self.datagrams) - 1 and self.index > 0

    def refused(self, answer: AnswerPacket) -> Exception:
        if self.index > 0 and answer.added_status[:1] == (OUT_OF_SEQUENCE,):
            return RepeatedBlockRefused(answer.status, answer.added_status, self.label)
        return super().refused(answer)

    def unknown_status(self, status: int) -> Exception:
        """Heard, neither stored nor refused: the outcome is unknown, and nothing is sent again."""
        where = ("the controller may or may not have stored the file" if self.last_block_sent else
                 f"after {self.done_bytes} of {self.total} bytes; the last block was not sent")
        return TransferError(f"{self.label}: answered with unknown status 0x{status:02X}: outcome "
                             f"unknown (PROTOCOL.md §3.1 does not define it); {where}. Nothing was "
                             "sent again; list the files to check.", outcome_unknown=True)

    def cancelled(self, reason: str) -> TransferCancelled:
        if self.last_block_sent:
            return TransferCancelled(
                f"{self.label}: {reason} after the last block was sent: the controller may or may "
                "not have stored the file; list the files to check.", outcome_unknown=True)
        return TransferCancelled(
            f"{self.label}: {reason} after {self.done_bytes} of {self.total} bytes; the last block "
            "was never sent, so the controller did not store the file.")

    def stalled_for(self, seconds: float) -> TransferError:
        if self.last_block_sent:
            return TransferError(
                f"{self.label}: the last block was sent but not confirmed within {seconds:.0f} s. "
                "The controller may or may not have stored the file; list the files to check.",
                outcome_unknown=True)
        return TransferError(
            f"{self.label}: no progress for {seconds:.0f} s after {self.done_bytes} of "
            f"{self.total} bytes (the transfer_stall limit). The file was not stored.")

    def stalled(self) -> bytes | None:
        if self.repeats >= self.block_retries:
            if self.last_block_sent:
                raise TransferError(
                    f"{self.label}: the last block was sent but never confirmed. The controller "
                    "may or may not have stored the file; list the files to check. It was not "
                    "sent again.", outcome_unknown=True)
            raise TransferError(
                f"{self.label}: the controller stopped answering after {self.done_bytes} of "
                f"{self.total} bytes. The file was not stored; nothing was restarted.")
        return self.datagrams[self.index]  # the same block again; the controller re-ACKs it
