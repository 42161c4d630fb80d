"""The controller's own words on screen (issue 11 items 2 and 4): its names and the executing job.

When a session starts, the name files come over the file port through hses_tui/context's loader
(the cached copy is shown at once, the download replaces it; ``n`` / the palette reload them); when
the executing job changes, its JBI is downloaded and cached by name. Both are reads on the file
port only, in workers: the robot port and the UI never wait for them (the client's file lock keeps
them behind any transfer the operator started). A parse problem is a warning in the Log, never a
broken screen; a failed download keeps the cached copy, marked as such. The name files are read
again every ``names_refresh`` seconds (someone may edit them on the pendant), only while the file
port is free; the screens change only when the content did (the loader compares hashes).
"""

from __future__ import annotations

import asyncio
import contextlib
from typing import Any, AsyncIterator, Awaitable

from hses_tui.client.errors import TransferCancelled
from hses_tui.context import ControllerFiles, JobListing, Names, cached_job, cached_names, load_job, load_names
from hses_tui.session import PanelRead, Update

from .widgets.job_listing import JobListingView


#: Why ours (or the operator's preview) stopped: the operator's file work took the port. The
#: Files screen tells it apart from Esc by these words.
GIVE_WAY = "the operator's file work goes first"

class ScreenContext:
    """Names and the executing job's listing for one app. ``names`` is always usable (empty: the
    bare address is shown)."""

    def __init__(self, app: Any) -> None:
        self.app = app
        self.names = Names()
        self.report: Any = None
        self.job: JobListing | None = None
        self.job_note = ""  # where the listing came from, when not just downloaded
        self.job_name = ""
        self.line: int | None = None
        self.history: list[str] = []  # the jobs seen executing, newest last (the caller of a called job)
        self.tasks: list[str] = []  # "sub 1 PICK-01": the sub tasks' jobs, read when the job changed
        self._in_transfer = ""  # which of ours ("names", "job") is on the file port now
        self._again: set[str] = set()  # ours cut short for the operator's file work: load again after it
        self._operator_work: list[_Work] = []  # the operator's file work, in the order it came
        self._port: asyncio.Lock | None = None  # theirs one at a time: the holder is on the port
        self._names_loading = False
        self._names_read_at: float | None = None  # app clock, when the last load of the names ended

    # ------------------------------------------------------------------ where
    def cache(self) -> ControllerFiles | None:
        client = self.app.client
        config = getattr(client, "config", None)
        if config is None:
            return None
        try:
            return ControllerFiles.of(config.host, config.robot_port)
        except Exception:  # no cache folder (no home): names still load, just not kept
            return None

    @property
    def _encoding(self) -> str:
        return getattr(getattr(self.app.client, "config", None), "encoding", "cp932")

    # ------------------------------------------------------------------ names
    def start(self) -> None:
        """A session started: show the cached names now, then load them from the controller."""
        local = getattr(self.app.settings, "names_file", None)
        try:
            self._use_names(cached_names(self.cache(), local, self._encoding))
        except Exception as error:  # a broken cache never stops the monitor
            self.app.log_event("names", f"cached names not usable: {error}")
        self.reload_names()

    def reload_names(self, quiet: bool = False) -> None:
        """Read the name files again (``quiet``: the periodic re-read, shown only if they changed)."""
        if self.app.client is None:
            return
        self._names_loading = True
        self.app.run_worker(self._load_names(quiet), group="names", exclusive=True, exit_on_error=False)

    def _refresh_names_when_due(self) -> None:
        """Once a second: the periodic re-read, when due and the file port is free (the operator's
        file work first; a load already under way is not started twice)."""
        period = float(getattr(self.app.settings, "names_refresh", 600.0) or 600.0)
        read_at = self._names_read_at
        if self._names_loading or read_at is None or self.app.client is None or self._busy():
            return
        if self.app.clock.monotonic() - read_at >= period:
            self.reload_names(quiet=True)

    # ------------------------------------------------------------------ the file port: the operator first
    def _on_port(self) -> "_Work | None":
        return next((work for work in self._operator_work if work.on_port), None)

    @property
    def operator_work(self) -> str:
        """The operator's file work on the file port now ("download MASTER.JBI", "file list
        *.JBI"), or "" (the name files and jobs read here are never the operator's)."""
        work = self._on_port()
        return work.what if work is not None else ""

    @contextlib.asynccontextmanager
    async def operators(self, what: str, passing: bool = False) -> AsyncIterator["_Work"]:
        """The operator's file work (a list, a preview, a transfer, a delete): ours gives way, and
        theirs goes one at a time in the order it came, so ``operator_work`` names the one on the
        port (several may be under way: a download asked for while a list runs waits behind it).
        One stopped while waiting never starts: TransferCancelled at its turn. ``passing``: a
        preview, which gives way to the operator's next file work too. Its call awaited through
        the work's ``run`` is cancelled by Esc also before its transfer begins."""
        work = _Work(what, passing)
        self.give_way()
        self._operator_work.append(work)
        if self._port is None:
            self._port = asyncio.Lock()
        try:
            async with self._port:
                if work.stopped:
                    raise TransferCancelled(f"{what}: {work.stopped}")
                work.on_port = True
                yield work
        finally:
            self._operator_work.remove(work)

    def give_way(self) -> None:
        """The operator starts file work (a list, a transfer, a preview): a name file or job of ours
        on the file port stops now (nothing of it is kept) and is read again once the port is free;
        so does the operator's preview (shown again when its row is selected again)."""
        for work in self._operator_work:
            if work.passing and not work.on_port:
                work.stopped = work.stopped or GIVE_WAY
        client = self.app.client
        if client is None or not getattr(client, "transferring", False):
            return
        holder = self._on_port()
        if self._in_transfer:
            self._again.add(self._in_transfer)
            client.cancel_transfer(GIVE_WAY)
        elif holder is not None and holder.passing:
            client.cancel_transfer(GIVE_WAY)

    #: Why an operator's file work stopped before its first request went out (Esc).
    STOPPED = "cancelled by the operator before it started; nothing was sent"

    def cancel_operator_work(self) -> list[str]:
        """Esc: end the operator's file work, never ours: the transfer on the port, and what waits
        behind it never starts (a stop is for all of it: an upload queued behind a list must
        not go out after the operator's Esc). What was cancelled, each said as such; a delete
        on the port is one request, not a transfer: it is not cancelled."""
        client, said = self.app.client, []
        for work in self._operator_work:
            if not work.on_port:
                if not work.stopped:
                    work.stopped = self.STOPPED  # its toast (session/words.explain) says so
                    said.append(f"{work.what}: cancelled by the operator before it started")
            elif client is not None and not self._in_transfer and getattr(client, "transferring", False):
                if client.cancel_transfer("cancelled by the operator"):
                    said.append(f"{work.what}: cancelled by the operator")
            elif (work.task is not None and not work.task.done() and not work.stopped
                  and (self._in_transfer or not getattr(client, "transferring", False))):
                # Its turn came, no transfer of its own begun (the port still held by ours, on it
                # or giving way; a request id): its first request is not out, nothing of it can
                # be kept. Only a transfer's work has a task (``run``); a delete is one request:
                # never cut.
                work.stopped = self.STOPPED
                work.task.cancel()
                said.append(f"{work.what}: cancelled by the operator before it started")
        return said

    def _busy(self) -> bool:
        # ``_in_transfer`` too: ours one at a time, so it always names the one of ours on the port
        # (a name file and the job read passing a free port in one moment: give_way cut the wrong one).
        client = self.app.client
        return bool(self._in_transfer or getattr(client, "transferring", False) or self._operator_work
                    or self.app.session.slots.held("file"))

    async def _port_free(self) -> None:
        while self._busy():  # a condition, checked a few times a second: the operator's work is first
            await asyncio.sleep(0.2)

    async def _load_names(self, quiet: bool = False) -> None:
        try:
            await self._load_names_now(quiet)
        finally:
            self._names_loading = False
            self._names_read_at = self.app.clock.monotonic()

    async def _load_names_now(self, quiet: bool) -> None:
        local = getattr(self.app.settings, "names_file", None)
        while True:
            self._again.discard("names")
            try:
                report = await load_names(_Behind(self, "names"), self.cache(), local)
            except Exception as error:  # a bug: the old names stay
                self.app.log_event("names", f"names not loaded: {error}")
                return
            if "names" not in self._again:
                break
            if not quiet:
                self._use_names(report)  # what was read meanwhile (the cache for the file cut short)
            await self._port_free()
        changed = report.changed or report.names.as_dict() != self.names.as_dict()
        if quiet and not changed:
            return  # the periodic re-read found the same names: nothing to redraw or to log
        self._use_names(report)
        if quiet:
            files = ", ".join(f.file for f in report.files if f.changed) or "a name file"
            self.app.log_event("names", f"the controller's names changed ({files}): shown now")
        self.app.log_event("names", f"{len(report.names)} names; {report.summary()}")
        for outcome in report.files:
            for warning in outcome.warnings:
                self.app.log_event("names", f"{outcome.file}: {warning}")

    def _use_names(self, report: Any) -> None:
        self.report = report
        self.names = report.names
        for panel in self.app.built_panels():  # one built later is told then (tui/updates.py)
            panel.on_names(self.names)

    def label(self, target: Any) -> str:
        """``B010 PART_COUNT`` or the bare address."""
        try:
            return self.names.label(target)
        except Exception:
            return str(target)

    # ------------------------------------------------------------------ the executing job
    def on_update(self, update: Update) -> None:
        """The session's listener: the dashboard's job read says which job runs at which line."""
        if isinstance(update, PanelRead) and update.panel == "job":
            info = getattr(update.data, "job", None)
            if info is not None:
                self.job_seen(str(info.name), int(info.line))

    def job_seen(self, name: str, line: int) -> None:
        changed = name != self.job_name
        if not changed and line == self.line:
            return  # the usual round: nothing to redraw (each redraw is CPU and bytes over SSH)
        self.line = line
        if changed:
            self.job_name = name
            if name and (not self.history or self.history[-1] != name):
                self.history = [*self.history, name][-8:]
            self.job, self.job_note = None, ""
            if name:
                online = self.app.client is not None  # a replay has none: nothing is downloaded
                try:
                    self.job = cached_job(self.cache(), name, self._encoding)
                    self.job_note = (("cached copy; checking the controller" if online else "cached copy")
                                     if self.job else "downloading" if online
                                     else "no connection")
                except Exception:
                    self.job = None
                if online:
                    self.app.run_worker(self._load_job(name), group="job listing", exclusive=True,
                                        exit_on_error=False)
        self._show_job()

    async def _load_job(self, name: str) -> None:
        for _attempt in range(3):  # again after giving way to the operator's file work
            self._again.discard("job")
            try:
                listing, outcome = await load_job(_Behind(self, "job"), self.cache(), name)
            except Exception as error:
                listing, note = None, f"not loaded: {error}"
                break
            note = "" if outcome.source == "controller" else outcome.detail
            if "job" not in self._again or name != self.job_name:
                break
            await self._port_free()
        if name != self.job_name:
            return  # another job runs by now
        if listing is not None or self.job is None:
            self.job = listing
        self.job_note = note
        self._show_job()  # now: the sub tasks' reads (up to 15 requests) come after it
        tasks = await self._sub_tasks()
        if name == self.job_name:
            self.tasks = tasks
            self._show_job()

    async def _sub_tasks(self) -> list[str]:
        """The jobs of the sub tasks that have one (0x73 instances 2.., PROTOCOL.md §5.4): reads,
        once per job change, until the controller refuses an instance (it has no more tasks)."""
        from hses_tui.protocol import HSESError

        found = []
        for task in range(1, 16):
            try:
                info = await self.app.client.read_job(task)
            except HSESError:
                break  # refused (no such task) or no answer: what was read stands
            if str(info.name):
                found.append(f"sub {task} {info.name} L{info.line}")
        return found

    def caller(self) -> str:
        """The job that called the executing one, when the previous job's listing calls it."""
        if len(self.history) < 2:
            return ""
        before = self.history[-2]
        try:
            listing = cached_job(self.cache(), before, self._encoding)
        except Exception:
            return ""
        calls = {c.upper() for c in listing.calls} if listing else set()
        return before if self.job_name.upper() in calls else ""

    def instruction(self) -> str:
        """The current line's instruction ("L4 MOVL V=500"), "" when not known."""
        if self.job is None or self.line is None:
            return ""
        line = self.job.line(self.line)
        return f"L{line.number} {line.text.strip()}" if line is not None else ""

    def tick(self) -> None:
        """Once a second: the status line's instruction only while the job read is fresh (the
        dashboard reads it; elsewhere it would be an old line shown as current); the names'
        periodic re-read."""
        self._show_line()
        self._refresh_names_when_due()

    def _show_line(self) -> None:
        session = self.app.session
        # Fresh, and that read brought a job: after a refused job read the line is not known.
        fresh = not session.stale("job") and getattr(session.reading("job").value, "job", None) is not None
        try:
            self.app.bar.change(job_line=self.instruction() if fresh else "")
        except Exception:  # before compose / after unmount
            pass

    def _show_job(self) -> None:
        self._show_line()
        caller = self.caller()
        for view in self.app.query(JobListingView).filter(".executing"):
            view.show_job(self.job, self.line, name=self.job_name, note=self.job_note, caller=caller,
                          tasks=self.tasks)


class _Work:
    """One piece of the operator's file work: ``on_port`` once its turn came; ``stopped``: why it
    will never start (Esc, or a preview giving way), "" while it may."""

    __slots__ = ("what", "passing", "on_port", "stopped", "task")

    def __init__(self, what: str, passing: bool) -> None:
        self.what, self.passing = what, passing
        self.on_port = False
        self.stopped = ""
        self.task: asyncio.Task[Any] | None = None

    async def run(self, call: Awaitable[Any]) -> Any:
        """``call``'s result, awaited as a task of its own: Esc before its transfer begins cancels
        that task (``cancel_operator_work``), said as TransferCancelled like an Esc during it."""
        task = self.task = asyncio.ensure_future(call)
        try:
            return await task
        except asyncio.CancelledError:
            outer = asyncio.current_task()
            if self.stopped and task.cancelled() and not (outer is not None and outer.cancelling()):
                raise TransferCancelled(f"{self.what}: {self.stopped}") from None
            raise  # the app closing: the worker itself is cancelled
        finally:
            self.task = None


class _Behind:
    """The client as the context's loads see it: each file waits until the operator's file work
    is done, and is marked as ours while it is read (so ``give_way`` can stop it)."""

    def __init__(self, context: ScreenContext, owner: str) -> None:
        self._context = context
        self._owner = owner
        self._client = context.app.client

    def __getattr__(self, name: str) -> Any:
        return getattr(self._client, name)

    async def _ours(self, call: Any) -> Any:
        await self._context._port_free()
        self._context._in_transfer = self._owner
        try:
            return await call()
        finally:
            self._context._in_transfer = ""

    async def list_files(self, pattern: str = "*.JBI") -> Any:
        return await self._ours(lambda: self._client.list_files(pattern))

    async def read_file(self, name: str, progress: Any = None) -> bytes:
        return await self._ours(lambda: self._client.read_file(name, progress))
