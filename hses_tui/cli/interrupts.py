"""Ctrl-C, SIGTERM and SIGHUP during a command on the blocking driver: a KeyboardInterrupt raised
where the command can still say truthfully what became of its work.

Without an event loop the signal's exception is raised wherever the main thread is. Mostly that
is a blocking socket read, which it ends at once (the read is not resumed, PEP 475), and the
transfer says how far it got (blocks._Transfer._run_blocking). But it must not land between a
datagram sent and counted (``Port.send``: a control command sent would be said not sent), nor
between a transfer sending a block and noting that it did (``_Transfer._on_answer``: an upload
would say its last block was never sent when it was), nor in ``write_atomically`` (its
temporary file could stay). There the signal is only noted; the channels' interrupt hook raises it before the
next datagram is read (blocking.py), or the command's end does.
"""

from __future__ import annotations

import sys
from typing import Any

_SIGNALS = ("SIGINT", "SIGTERM", "SIGHUP")


def _safe_points() -> set:
    """The code during which an interrupt waits: only of the modules already loaded (``status``
    loads no file transfer, and none can be under way)."""
    codes = set()
    transport = sys.modules.get("hses_tui.client.transport")
    if transport is not None:  # between sendto and counting it sent (cmd_control reads the count)
        codes.add(transport.Port.send.__code__)
    blocks = sys.modules.get("hses_tui.client.blocks")
    if blocks is not None:
        codes.add(blocks._Transfer._on_answer.__code__)
    oneblock = sys.modules.get("hses_tui.client.oneblock")
    if oneblock is not None:  # between a one-block upload's block sent and noted sent
        codes.add(oneblock._send_block.__code__)
    files = sys.modules.get("hses_tui.client.files")
    if files is not None:
        codes.add(files.write_atomically.__code__)
    return codes


class DeferredInterrupts:
    """Context manager: the three signals raise KeyboardInterrupt, at once or at the next safe
    point; ``check`` is the channels' interrupt hook."""

    def __init__(self) -> None:
        self.pending = False
        self._saved: dict[int, Any] = {}

    def __enter__(self) -> "DeferredInterrupts":
        import _signal as signal  # what signal.signal calls; signal.py's enums cost 3 M instructions (issue 14)
        for name in _SIGNALS:
            number = getattr(signal, name, None)
            if number is None:
                continue
            try:
                self._saved[number] = signal.signal(number, self._signalled)
            except ValueError:  # main() called from another thread: its signals stay as they are
                break
        return self

    def _signalled(self, signum: int, frame: Any) -> None:
        codes = _safe_points()
        while frame is not None:
            if frame.f_code in codes:
                self.pending = True  # raised by check() before the next read
                return
            frame = frame.f_back
        raise KeyboardInterrupt

    def check(self) -> None:
        if self.pending:
            self.pending = False
            raise KeyboardInterrupt

    def attach(self, client: Any) -> None:
        """Make ``check`` the interrupt hook of both of ``client``'s channels (blocking.py)."""
        for channel in (client._robot, client._file):
            if channel is not None:
                channel.interrupt = self.check

    def __exit__(self, kind: Any, value: Any, trace: Any) -> None:
        import _signal as signal
        for number, handler in self._saved.items():
            signal.signal(number, handler)
        if kind is None:
            self.check()  # noted at the very end (the work is done): still an interrupt, exit 130
