"""Waiter: the slot one request's answer arrives in, able to resume its task at once.

An ``asyncio.Future`` resumes the task that awaits it through ``loop.call_soon``: one more pass
of the event loop (and one more ``epoll_wait``) per answer. A round trip of ~30 us is mostly
those passes (bench/RESULTS.md, benchmark 1), so the socket callback resumes the task directly
instead: ``set_result(answer, now=True)`` runs the task's wake-up on the spot.

That is only done where no task is running (the loop is executing the socket's reader callback,
so no task can be), and never for cancellation, which may come from inside another task. Every
other completion goes through ``call_soon``, as a Future's would.

The class speaks asyncio's future protocol (``_asyncio_future_blocking``, ``add_done_callback``,
``cancel``, ``result``): it is what ``Task`` needs of an awaitable it waits on, and no more.
"""

from __future__ import annotations

import contextvars
import math
from typing import Any, Callable

from ._aio import asyncio

__all__ = ["Waiter"]

_PENDING, _DONE, _CANCELLED = 0, 1, 2


def _current_task(loop):
    """asyncio.current_task, put in its own place at the first call (asyncio imported then)."""
    global _current_task
    _current_task = asyncio.current_task
    return _current_task(loop)


class Waiter:
    """One answer to wait for, with a deadline the channel's timer enforces."""

    # ``_state`` is 0 while pending: the file port's follow and the transfers read it directly
    # (transport.py, files.py), once per datagram or file, rather than calling ``done()``.
    __slots__ = ("_loop", "_state", "_result", "_exception", "_callbacks", "deadline",
                 "_asyncio_future_blocking")

    def __init__(self, loop: asyncio.AbstractEventLoop, deadline: float = math.inf) -> None:
        self._loop = loop
        self._state = _PENDING
        self._result: Any = None
        self._exception: BaseException | None = None
        self._callbacks: list[tuple[Callable, contextvars.Context | None]] = []
        self.deadline = deadline
        self._asyncio_future_blocking = False  # asyncio's marker: "a Task may wait on me"

    # -- what Task uses --------------------------------------------------------------------------
    def get_loop(self) -> asyncio.AbstractEventLoop:
        return self._loop

    def add_done_callback(self, fn: Callable, *, context: contextvars.Context | None = None) -> None:
        if self._state != _PENDING:
            self._loop.call_soon(fn, self, context=context)
        else:
            self._callbacks.append((fn, context))

    def remove_done_callback(self, fn: Callable) -> int:
        before = len(self._callbacks)
        self._callbacks = [(f, c) for f, c in self._callbacks if f != fn]
        return before - len(self._callbacks)

    def cancel(self, msg: Any = None) -> bool:
        if self._state != _PENDING:
            return False
        self._state = _CANCELLED
        self._exception = asyncio.CancelledError() if msg is None else asyncio.CancelledError(msg)
        self._schedule()
        return True

    def done(self) -> bool:
        return self._state != _PENDING

    def cancelled(self) -> bool:
        return self._state == _CANCELLED

    def result(self) -> Any:
        if self._state == _PENDING:
            raise asyncio.InvalidStateError("the answer has not arrived")
        if self._exception is not None:
            raise self._exception
        return self._result

    def exception(self) -> BaseException | None:
        if self._state == _PENDING:
            raise asyncio.InvalidStateError("the answer has not arrived")
        if self._state == _CANCELLED:
            raise self._exception  # type: ignore[misc]
        return self._exception

    def __await__(self):
        if self._state == _PENDING:
            self._asyncio_future_blocking = True
            yield self
        return self.result()

    __iter__ = __await__

    # -- what the channel uses -------------------------------------------------------------------
    def set_result(self, result: Any, now: bool = False) -> None:
        """Complete with ``result``; ``now``: resume the waiting task before returning."""
        if self._state == _PENDING:
            self._state, self._result = _DONE, result
            if not self._callbacks:
                return  # nobody to resume (a blocking driver's transfer): asyncio not looked up
            if now and _current_task(self._loop) is None:
                self._run_callbacks()
            else:
                self._schedule()

    def set_exception(self, error: BaseException) -> None:
        if self._state == _PENDING:
            self._state, self._exception = _DONE, error
            self._schedule()

    def _schedule(self) -> None:
        callbacks, self._callbacks = self._callbacks, []
        for fn, context in callbacks:
            self._loop.call_soon(fn, self, context=context)

    def _run_callbacks(self) -> None:
        callbacks, self._callbacks = self._callbacks, []
        for fn, context in callbacks:
            try:
                if context is None:
                    fn(self)
                else:
                    context.run(fn, self)
            except (SystemExit, KeyboardInterrupt):
                raise
            except BaseException as exc:  # as the loop treats a failing callback: report, go on
                self._loop.call_exception_handler({
                    "message": "exception in a waiter callback", "exception": exc, "future": self})
