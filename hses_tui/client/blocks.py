"""Lock-step block transfers on the file port (PROTOCOL.md §9.3), driven from the socket callback.

Each block is answered (ACKed, or followed by the next data block) the moment it arrives, inside
the datagram callback, before any bookkeeping, instead of waking a coroutine per block: a
transfer costs one event-loop pass per block, and the caller, awaiting the outcome, is resumed
in the pass that brings the last one (waiter.py).

The file port counts in ``client.stats`` but does not move the link state (ONLINE / TIMING OUT
/ OFFLINE): that describes the robot port the monitor polls; a silent file port alone must not
make the status bar say the controller is offline.

Recovery (§10 leaves it to the client): one timer watches for progress. When a block or ACK
does not come within ``file_timeout``, a download repeats its last ACK and an upload its last data
block, up to ``block_retries`` times; then the transfer fails with TransferError.
"""

from __future__ import annotations

import asyncio
import time
from typing import TYPE_CHECKING, Any, Callable

from hses_tui.protocol import LAST_BLOCK, AnswerPacket, ControllerError, Service, file_ack

from .errors import TransferError
from .waiter import Waiter

if TYPE_CHECKING:
    from .client import HSESClient
    from .transport import Exchange

__all__ = ["Download", "Upload", "NothingArrived"]

Progress = Callable[[int, "int | None"], None]


class NothingArrived(Exception):
    """No first block came at all: the caller may start a read again with a new request id."""


class _Transfer:
    """Common part: the outcome future, the progress timer and the repeat counter."""

    def __init__(self, client: "HSESClient", exchange: "Exchange", label: str,
                 progress: Progress | None) -> None:
        self.client = client
        self.exchange = exchange
        self.label = label
        self.progress = progress
        self.loop = asyncio.get_running_loop()
        # Resolved from the socket callback, which then resumes the caller at once (waiter.py).
        self.outcome = Waiter(self.loop)
        self.timeout = client.config.file_timeout
        self.block_retries = client.config.block_retries
        self.repeats = 0
        self.last_send = self.last_progress = time.monotonic()
        self._timer: asyncio.TimerHandle | None = None
        self._send = exchange.channel.send  # once per block: skip the Exchange hop
        exchange.handler = self._on_answer
        exchange.on_abort = self.fail

    async def run(self, first: bytes) -> Any:
        """Send ``first`` and wait for the transfer's outcome."""
        try:
            self.send(first)
            self._timer = self.loop.call_later(self.timeout, self._check)
            return await self.outcome
        finally:
            if self._timer is not None:
                self._timer.cancel()
            self.exchange.handler = None
            self.exchange.on_abort = None

    def send(self, datagram: bytes) -> None:
        self._send(datagram)
        self.last_send = time.monotonic()

    # -- outcome --------------------------------------------------------------------------------
    def finish(self, result: Any) -> None:
        if not self.outcome.done():
            self.outcome.set_result(result, now=True)

    def fail(self, error: BaseException) -> None:
        if not self.outcome.done():
            self.outcome.set_exception(error)

    # -- the socket side ------------------------------------------------------------------------
    def _on_answer(self, answer: AnswerPacket) -> None:
        if self.outcome.done():
            self.client.stats.discarded_duplicate += 1
            return
        try:
            if answer.status:  # not answer.ok
                self.client.stats.answered += 1
                self.fail(ControllerError(answer.status, answer.added_status, self.label))
                return
            self.on_answer(answer)
        except Exception as error:  # a progress callback or a socket error: end the transfer
            self.fail(error)

    def progressed(self) -> None:
        self.client.stats.answered += 1
        self.last_progress = time.monotonic()
        self.repeats = 0

    # -- the timer side -------------------------------------------------------------------------
    def _reschedule(self) -> None:
        if self._timer is not None:
            self._timer.cancel()
        self._timer = self.loop.call_later(self.timeout, self._check)

    def _check(self) -> None:
        if self.outcome.done():
            return
        idle = time.monotonic() - max(self.last_progress, self.last_send)
        if idle < self.timeout:
            self._timer = self.loop.call_later(self.timeout - idle, self._check)
            return
        self.client.stats.timeouts += 1
        try:
            repeat = self.stalled()
        except BaseException as error:
            self.fail(error)
            return
        if repeat is not None:
            self.repeats += 1
            self.client.stats.retries += 1
            try:
                self.send(repeat)
            except OSError as error:
                self.fail(error)
                return
        self._timer = self.loop.call_later(self.timeout, self._check)

    # -- per direction --------------------------------------------------------------------------
    def on_answer(self, answer: AnswerPacket) -> None:
        raise NotImplementedError

    def stalled(self) -> bytes | None:
        """The datagram to repeat, or raise to end the transfer."""
        raise NotImplementedError


class Download(_Transfer):
    """Controller -> PC (file list 0x32, file save 0x16): collect blocks 1..n, ACK each."""

    def __init__(self, client: "HSESClient", exchange: "Exchange", service: Service, label: str,
                 progress: Progress | None, first_timeout: float | None = None) -> None:
        super().__init__(client, exchange, label, progress)
        self.service = service
        # A batch backup is prepared before its first block comes (seconds to minutes, §9.5).
        self.block_timeout = self.timeout
        if first_timeout is not None:
            self.timeout = first_timeout
        self.chunks: list[bytes] = []
        self.done_bytes = 0
        self.expected = 1
        self.last_ack: bytes | None = None

    def on_answer(self, answer: AnswerPacket) -> None:
        number = answer.block & ~LAST_BLOCK
        if number == 0 and answer.last and self.expected == 1:
            # A bare 0x8000_0000 single answer (moto-hses' mock does this): the whole result in
            # one packet, nothing to acknowledge.
            self.progressed()
            if self.progress:
                self.progress(len(answer.data), len(answer.data))
            self.finish(answer.data)
            return
        if number < self.expected:
            # A duplicate, or a resend after our ACK was lost. Not ACKed again: each extra ACK
            # makes the controller send the next block once more and the copies would multiply.
            self.client.stats.discarded_duplicate += 1
            return
        if number > self.expected:
            self.client.stats.discarded_malformed += 1  # out of sequence: never leave a gap
            return
        # The ACK first: the controller waits for it (lock-step), our bookkeeping need not.
        self.last_ack = file_ack(self.service, self.exchange.request_id, answer.block)
        self.send(self.last_ack)
        self.progressed()
        if self.timeout != self.block_timeout:  # the first block came: back to the block pace
            self.timeout = self.block_timeout
            self._reschedule()
        self.chunks.append(answer.data)
        self.done_bytes += len(answer.data)
        if answer.last:
            if self.progress:
                self.progress(self.done_bytes, self.done_bytes)
            self.finish(b"".join(self.chunks))
            return
        self.expected += 1
        if self.progress:
            self.progress(self.done_bytes, None)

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
    """PC -> controller (file load 0x15): the request, then data blocks, each ACKed (§9.3)."""

    def __init__(self, client: "HSESClient", exchange: "Exchange", label: str,
                 packets: list[tuple[int, bytes]], sizes: list[int],
                 progress: Progress | None) -> None:
        super().__init__(client, exchange, label, progress)
        self.packets = packets  # (block number the ACK must carry, datagram); [0] the request
        self.sizes = sizes
        self.index = 0
        self.done_bytes = 0
        self.total = sum(sizes)

    def on_answer(self, answer: AnswerPacket) -> None:
        if answer.block != self.packets[self.index][0]:
            self.client.stats.discarded_duplicate += 1  # the ACK of an earlier block, repeated
            return
        index = self.index + 1
        if index < len(self.packets):
            self.send(self.packets[index][1])  # the next block first: the controller waits for it
        self.progressed()
        self.done_bytes += self.sizes[self.index]
        if self.index and self.progress:
            self.progress(self.done_bytes, self.total)
        self.index = index
        if index == len(self.packets):
            self.finish(None)

    def stalled(self) -> bytes | None:
        if self.repeats >= self.block_retries:
            if self.index == len(self.packets) - 1 and self.index > 0:
                raise TransferError(
                    f"{self.label}: the last block was sent but never confirmed. The controller "
                    "may or may not have stored the file; list the files to check. It was not "
                    "sent again.", outcome_unknown=True)
            raise TransferError(
                f"{self.label}: the controller stopped answering after {self.done_bytes} of "
                f"{self.total} bytes. The file was not stored; nothing was restarted.")
        return self.packets[self.index][1]  # the same block again; the controller re-ACKs it
