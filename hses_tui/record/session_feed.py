"""Recording a ControllerSession's rounds (``hses-tui --host H --record FILE``): the app's own
poll loop reads what a recording needs, nothing polls twice.

The recorder registers one read with the session ("record": job, positions, torque, watched
values, after the session's status and alarms of the same round) and listens to its updates.
A round is written when that read arrives; a round whose status or record read got no answer
is written as lost (every field unknown), never as the previous values.
"""

from __future__ import annotations

import time
from typing import Any, Callable, Sequence

from hses_tui.session import AlarmsRead, LinkChanged, PanelRead, ReadFailed, StatusRead

from . import codec
from .recorder import Recorder
from .rounds import RoundReader, Target
from .writer import RecordingError

PANEL = "record"


class SessionRecorder:
    """Attach to ``session`` (its client connected); ``close()`` writes the end and detaches.
    ``on_error(text)`` is called once if the file cannot be written (the recording stops, the
    session goes on)."""

    def __init__(self, session: Any, recorder: Recorder, targets: Sequence[Target] = (),
                 group: str = "R1", on_error: Callable[[str], Any] = lambda text: None,
                 wall: Callable[[], float] = time.time) -> None:
        self.session = session
        self.recorder = recorder
        self.on_error = on_error
        self.wall = wall
        self.problem = ""
        self._reader = RoundReader(session.client, targets, group)
        self._status: Any = None
        self._rtt: float | None = None
        self._alarms: list[Any] | None = None
        self._failed = ""  # why a read of the current round failed
        session.subscribe(self._update)
        session.register(PANEL, self._read)

    async def _read(self, client: Any) -> dict[str, Any]:
        self._reader.client = client
        return await self._reader.read_rest()

    def _update(self, update: Any) -> None:
        if self.problem:
            return
        if isinstance(update, StatusRead):
            if self._status is not None:  # the last round never reached the record read
                self._lost(self._failed or "the round ended early (no answer)")
            self._status, self._rtt, self._alarms, self._failed = update.status, update.rtt_ms, None, ""
        elif isinstance(update, AlarmsRead):
            self._alarms = list(update.alarms)
        elif isinstance(update, PanelRead) and update.panel == PANEL and self._status is not None:
            status = self._status
            if self._failed:  # the alarm read of this round failed: not known
                alarms = None
            elif status.alarm or status.error:
                alarms = codec.alarms_out(self._alarms) if self._alarms is not None else None
            else:
                alarms = codec.alarms_out(self._alarms) if self._alarms else []
            fields = {"rtt_ms": None if self._rtt is None else round(self._rtt, 2),
                      "status": codec.status_out(status), "alarms": alarms, **update.data,
                      "link": self.session.link}
            self._status = None  # one round, one record
            self._add(fields)
        elif isinstance(update, ReadFailed):
            if update.panel in ("status", PANEL):
                self._lost(update.reason)
            elif self._status is not None:
                self._failed = update.reason  # the alarms: the round may still go on
        elif isinstance(update, LinkChanged):
            pass  # written with the next round

    def _lost(self, reason: str) -> None:
        fields: dict[str, Any] = {name: None for name in codec.FIELDS}
        fields["lost"] = reason
        fields["link"] = self.session.link
        self._status = None
        self._add(fields)

    def _add(self, fields: dict[str, Any]) -> None:
        try:
            self.recorder.add(self.wall(), fields)
        except RecordingError as exc:
            self.problem = str(exc)
            self.recorder.writer.abandon()
            self._detach()
            self.on_error(self.problem)

    def _detach(self) -> None:
        self.session.unsubscribe(self._update)
        self.session.unregister(PANEL)

    def close(self, why: str = "stopped") -> None:
        if self.problem:
            return
        self._detach()
        try:
            self.recorder.close(why)
        except RecordingError as exc:
            self.recorder.writer.abandon()
            self.problem = str(exc)


__all__ = ["PANEL", "SessionRecorder"]


async def record_session(session: Any, recorder: Recorder, targets: Sequence[Target] = (),
                         group: str = "R1", duration: float | None = None) -> str:
    """The headless recorder: ``session`` (connected, no app) polls, a SessionRecorder writes,
    until ``duration`` seconds have passed, the file cannot be written, or the task is
    cancelled. Returns "" or the file problem; the recording is left open for the caller to
    close (with why it stopped)."""
    import asyncio

    failed = asyncio.Event()
    feed = SessionRecorder(session, recorder, targets, group, on_error=lambda text: failed.set())
    poll = asyncio.create_task(session.run(), name="record poll")
    stop = asyncio.create_task(failed.wait(), name="record problem")
    try:
        await asyncio.wait({poll, stop}, timeout=duration, return_when=asyncio.FIRST_COMPLETED)
        if poll.done() and not poll.cancelled() and poll.exception() is not None:
            raise poll.exception()  # type: ignore[misc]
    finally:
        for task in (poll, stop):
            task.cancel()
        await asyncio.gather(poll, stop, return_exceptions=True)
        if not feed.problem:
            feed._detach()
    return feed.problem
