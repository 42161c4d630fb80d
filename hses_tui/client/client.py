"""HSESClient: one object per controller, both ports, one path to the wire (``execute``).

Rules this module enforces (docs/ARCHITECTURE.md, PROTOCOL.md §10):
- permissions are checked before anything is sent;
- only Kind.READ is ever retried, each retry with a new request id and counted;
- a write or control command that gets no answer raises OutcomeUnknown and is not resent.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any, Awaitable, Callable, Iterable, Sequence

from hses_tui import protocol as P
from hses_tui.protocol import Division, Kind, Operation  # P.VarType when used (start-up, issue 14)
from hses_tui.protocol.encoding import check_encoding  # not text.py: no Text value for status

from ._aio import Later, asyncio
from .gate import NEW, RETRY, STOP, Gate
from .errors import NotPermitted, OutcomeUnknown, Unreachable, known_model
from .link import Link, LinkState, LinkStats
from .transport import Channel, open_channel

_detect: Any = Later("hses_tui.client.detect", globals(), "_detect")  # imported when first used:
_files: Any = Later("hses_tui.client.files", globals(), "_files")  # status needs neither

__all__ = ["ClientConfig", "Permissions", "HSESClient"]

Progress = Callable[[int, "int | None"], None]
_STATUS = ("status",)  # the status read's key in HSESClient._reads


class ClientConfig:
    """How to reach one controller and how patient to be with it.

    ``timeout`` is per robot-port request, ``file_timeout`` per file block. ``retries`` applies to
    reads only. ``max_in_flight`` > 1 lets reads overlap (bursts); 1 is safe for every controller.
    ``variable_counts`` maps VarType (or its name) to the controller's count when the
    variable-extension option changes the standard ranges (PROTOCOL.md §7); ranges written
    with ``write_range`` are checked against it (or the standard count) before sending.
    ``block_retries``: repeats of a lost block / ACK in a file transfer before it fails.
    ``max_download_size`` / ``max_list_size``: bytes a download / a file list may reach before it
    is stopped (a controller or fault that never sends the last block); 64 MiB is above the
    largest real controller file, a batch CMOS image. ``transfer_stall``: seconds a transfer may
    go without progress (a new block, or the ACK of one) before it ends, whatever repeats are left.
    ``offline_after``: consecutive timeouts that make the link OFFLINE.
    ``id_reuse_age``: seconds a request id stays unused after its exchange ended (answered or
    not), so that a copy of its answer delivered late can never match a newer request
    (PROTOCOL.md §10; 12 s covers copies 0.1-10 s late). ``local_ports``: how many local UDP
    ports a port's traffic may rotate through when ids run short; the two together cap one
    client at 255 x local_ports / id_reuse_age requests per second (1,360 by default).
    ``stop_wait``: seconds a stop (HOLD ON, servo OFF) waits for the request in flight before it
    goes out beside it (a controller answers within ~20 ms; one that is still busy may refuse
    the stop as busy, shown as such and never resent: docs/ARCHITECTURE.md, "A stop goes first").
    """

    # A plain class, not a frozen dataclass: creating that one cost 3 M instructions at every
    # start of the CLI (issue 14, start-up). Same constructor, validation, frozenness, ==, repr.
    _FIELDS = ("host", "robot_port", "file_port", "timeout", "file_timeout", "retries", "retry_delay",
               "max_in_flight", "encoding", "variable_counts", "block_retries", "max_download_size",
               "max_list_size", "transfer_stall", "offline_after", "id_reuse_age", "local_ports",
               "stop_wait")
    __slots__ = _FIELDS

    def __init__(self, host: str,
                 robot_port: int = 10040,
                 file_port: int = 10041,
                 timeout: float = 0.5,
                 file_timeout: float = 2.0,
                 retries: int = 2,
                 retry_delay: float = 0.05,
                 max_in_flight: int = 1,
                 encoding: str = "cp932",
                 variable_counts: dict | None = None,
                 block_retries: int = 4,
                 max_download_size: int = 64 * 1024 * 1024,
                 max_list_size: int = 4 * 1024 * 1024,
                 transfer_stall: float = 60.0,
                 offline_after: int = 3,
                 id_reuse_age: float = 12.0,
                 local_ports: int = 64,
                 stop_wait: float = 0.1) -> None:
        values = locals()
        for name in self._FIELDS:
            object.__setattr__(self, name, values[name])
        if self.timeout <= 0 or self.file_timeout <= 0:
            raise ValueError("timeouts must be positive")
        if self.retries < 0 or self.block_retries < 0:
            raise ValueError("retries must be zero or more")
        if self.max_download_size < 1 or self.max_list_size < 1 or not self.transfer_stall > 0:
            raise ValueError("transfer limits must be positive")
        if self.id_reuse_age < 0 or self.offline_after < 1 or self.retry_delay < 0:
            raise ValueError("id_reuse_age and retry_delay must be >= 0, offline_after >= 1")
        if not 1 <= self.local_ports <= 1024:
            raise ValueError("local_ports must be between 1 and 1024")
        if not 1 <= self.max_in_flight <= 200:
            raise ValueError("max_in_flight must be between 1 and 200")
        for port in (self.robot_port, self.file_port):
            if not 0 < port < 65536:
                raise ValueError(f"port {port} is not between 1 and 65535")
        check_encoding(self.encoding)

    def _values(self) -> tuple:
        return tuple(getattr(self, name) for name in self._FIELDS)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"ClientConfig is frozen: cannot assign to {name!r}")

    __delattr__ = __setattr__

    def __eq__(self, other: object) -> bool:
        return self._values() == other._values() if type(other) is type(self) else NotImplemented

    def __hash__(self) -> int:
        return hash(self._values())

    def __repr__(self) -> str:
        return "ClientConfig(" + ", ".join(f"{n}={getattr(self, n)!r}" for n in self._FIELDS) + ")"


class Permissions:
    """What this client may change. Mutable on purpose: the app arms writes at run time.
    A plain class (a dataclass cost 1 M instructions at start-up, issue 14)."""

    __slots__ = ("writes", "control")

    def __init__(self, writes: bool = False, control: bool = False) -> None:
        self.writes = writes
        self.control = control

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return (self.writes, self.control) == (other.writes, other.control)

    __hash__ = None  # mutable, as the dataclass was

    def __repr__(self) -> str:
        return f"Permissions(writes={self.writes!r}, control={self.control!r})"


def _vartype(var: "P.VarType | str") -> P.VarType:
    if isinstance(var, P.VarType):
        return var
    try:
        return P.VarType[str(var).upper()]
    except KeyError:
        raise P.InvalidRequest(f"unknown variable type {var!r} (B, I, D, R, S, P, BP, EX, M, IO)") from None


_STOPS: set[tuple[int, bytes]] = set()  # (instance, data) of 0x83 that stop: made when first needed


def stops_robot(op: Operation) -> bool:
    """HOLD ON or servo OFF (0x83 instance 1 / 2, PROTOCOL.md §5.15): a stop goes before any
    queued request (gate.py). HOLD OFF, servo ON, START and the others set the robot going or
    change its set-up: they wait their turn, as the operator confirmed them."""
    if op.command != 0x83:
        return False
    if not _STOPS:
        _STOPS.update((stop.instance, stop.payload) for stop in (P.set_hold(True), P.set_servo(False)))
    return (op.instance, op.payload) in _STOPS


class _Garbled(Exception):
    """Only answers that did not fit the request came before its deadline."""

    def __init__(self, error: P.ProtocolError) -> None:
        super().__init__(str(error))
        self.error = error


class HSESClient:
    """An asyncio client for one controller (robot port and file port).

    Use ``async with HSESClient(config) as client:`` or ``open()``/``close()``. Every robot command
    goes through ``execute(op)``; the other methods are conveniences built on it.
    """

    def __init__(self, config: ClientConfig, permissions: Permissions | None = None) -> None:
        self.config = config
        self.permissions = permissions if permissions is not None else Permissions()
        self.stats = LinkStats()
        self._link = Link(self.stats, offline_after=config.offline_after)
        self.info: _detect.ControllerInfo | None = None
        self._s_width: int | None = None
        self._robot: Channel | None = None
        self._file: Channel | None = None
        self._slots = Gate(config.max_in_flight)
        self._transfer: Any = None  # the file transfer under way (blocks._Transfer), if any
        # The operation of a read asked again and again (a watch list, a poll): by its arguments
        # as given and the S width, so the next time costs one dict lookup (bench 3).
        self._reads: dict[tuple, Operation] = {}

    @property
    def _file_lock(self) -> "asyncio.Lock":
        """Serialises file transfers. Made when first needed: asyncio is imported then (_aio.py),
        so a blocking driver reading the robot port never loads it."""
        lock = self.__dict__.get("_file_lock_made")
        if lock is None:
            lock = self.__dict__["_file_lock_made"] = asyncio.Lock()
        return lock

    # -- lifecycle ------------------------------------------------------------------------------
    async def open(self) -> "HSESClient":
        """Create both UDP sockets (nothing is sent). OSError if the host does not resolve."""
        if self._robot is None:
            self._robot = await open_channel(self.config.host, self.config.robot_port,
                                             Division.ROBOT, self.stats, self.config.id_reuse_age,
                                             self.config.local_ports)
        if self._file is None:
            self._file = await open_channel(self.config.host, self.config.file_port,
                                            Division.FILE, self.stats, self.config.id_reuse_age,
                                            self.config.local_ports)
        return self

    async def close(self) -> None:
        for channel in (self._robot, self._file):
            if channel is not None:
                channel.close()
        self._robot = self._file = None

    async def __aenter__(self) -> "HSESClient":
        return await self.open()

    async def __aexit__(self, *exc: object) -> None:
        await self.close()

    @property
    def link(self) -> LinkState:
        """ONLINE / TIMING_OUT / OFFLINE, derived from recent answers and timeouts."""
        return self._link.state

    def add_link_listener(self, listener: Callable[[LinkState, LinkState], None]) -> None:
        """``listener(old, new)`` on every connection-state change."""
        self._link.add_listener(listener)

    @property
    def s_width(self) -> int:
        """16 or 32: the S-variable width, known after ``detect()`` (PROTOCOL.md §5.24)."""
        if self.info is not None:
            return self.info.s_width
        return self._s_width or 16

    async def probe_s_width(self) -> int:
        """Probe (once) whether 32-byte S variables (0x8C) exist; cheaper than a full detect()."""
        if self.info is None and self._s_width is None:
            self._s_width = await _detect.probe_s_width(self)
        return self.s_width

    @property
    def address(self) -> str:
        return f"{self.config.host}:{self.config.robot_port}"

    # -- the path to the wire -------------------------------------------------------------------
    def check_permitted(self, kind: Kind, label: str) -> None:
        """NotPermitted unless this kind of operation is armed."""
        if kind is Kind.WRITE and not self.permissions.writes:
            raise NotPermitted(f"{label}: writes are not allowed (read-only); "
                               "start with --allow-writes or arm writes first. Nothing was sent.",
                               label)
        if kind is Kind.CONTROL and not self.permissions.control:
            raise NotPermitted(f"{label}: control commands are not allowed; "
                               "start with --allow-control or arm control first. Nothing was sent.",
                               label)

    async def execute(self, op: Operation) -> Any:
        """Send ``op`` on the robot port and return its decoded result.

        A stop (HOLD ON, servo OFF: ``stops_robot``) takes the next free slot before any queued
        request, or goes out beside the one in flight after ``stop_wait``.

        Raises NotPermitted (nothing sent), ControllerError (refused), ProtocolError (a read's
        answer was garbled on every attempt), Unreachable (a read timed out on every attempt) or
        OutcomeUnknown (a write or control command got no answer, or one that could not be
        understood; it was sent once and not resent).
        """
        attempts = self._admit(op)
        channel = self._robot
        if channel is None:
            raise RuntimeError("the client is not open (use 'async with client' or open())")
        timeout = self.config.timeout
        slots = self._slots
        if not slots.take_now():
            await slots.take(STOP if op.kind is Kind.CONTROL and stops_robot(op) else NEW,
                             self.config.stop_wait)
        held = True
        try:
            for attempt in range(attempts):
                if attempt:
                    self.stats.retries += 1
                    if slots.stop_waits():  # it goes out before this retry, not after all (gate.py)
                        held = False
                        slots.give()
                        await slots.take(RETRY)
                        held = True
                    await self._pause(self.config.retry_delay)
                exchange = (channel.try_open_exchange(op.service)
                            or await channel.open_exchange(op.service))
                try:
                    sent_at = self._send(op, exchange)
                    answer = await exchange.receive(timeout)
                    if not answer.status:
                        try:
                            value = op.result(answer)
                        except P.ProtocolError as misfit:
                            answer, value = await self._fitting(op, exchange, misfit,
                                                                sent_at + timeout)
                        if not answer.status:
                            exchange.close()
                            self._link.answered(time.perf_counter() - sent_at)
                            return value
                except TimeoutError:
                    exchange.close(timed_out=True)
                    self._link.timed_out()
                    continue
                except _Garbled as only:
                    exchange.close(timed_out=True)  # a fitting answer may still be on its way
                    self._link.answered(time.perf_counter() - sent_at)
                    answer, unfit = None, only.error  # already counted (as late)
                except BaseException:
                    exchange.close()
                    raise
                else:
                    exchange.close()
                    self._link.answered(time.perf_counter() - sent_at)
                    unfit = None
                self._settle(op, answer, unfit, attempt == attempts - 1)
        finally:
            if held:
                slots.give()
        raise self._unanswered(op, attempts)

    # The rules of one request, as functions that decide: ``execute`` above and the blocking
    # driver's plain-function path (blocking.py) share them, each with its own way of waiting.
    def _admit(self, op: Operation) -> int:
        """How many attempts ``op`` may have, after its permission check (NotPermitted, nothing
        sent): a read 1 + ``retries``, each with a new request id; anything else exactly one."""
        kind = op.kind
        if kind is Kind.READ:
            return 1 + self.config.retries
        self.check_permitted(kind, op.label)
        return 1

    def _send(self, op: Operation, exchange) -> float:
        """Send ``op`` on ``exchange``; when it went (perf_counter). Unreachable if the system
        refused it: the id is released, nothing was sent."""
        datagram = op.datagram(exchange.request_id)
        sent_at = time.perf_counter()
        try:
            exchange.channel.send(datagram)  # Exchange.send, one call less
        except OSError as exc:
            exchange.close()
            raise Unreachable(f"{op.label}: cannot send to {self.address}: "
                              f"{exc.strerror or exc}. Nothing was sent.", op.label) from None
        return sent_at

    def _refit(self, op: Operation, answer: P.AnswerPacket) -> tuple[P.AnswerPacket, Any]:
        """One more answer during the fit wait: (answer, value) when it fits, (answer, None) for
        an error answer (it fits any request of its service: ``_settle`` says what it means);
        ProtocolError when it does not fit either."""
        if answer.status:
            return answer, None
        return answer, op.result(answer)

    def _settle(self, op: Operation, answer: "P.AnswerPacket | None",
                unfit: "P.ProtocolError | None", last: bool) -> None:
        """An answer with an error status, or whose content could not be read (``unfit``: only
        misfits came): raise what it means, or return when a read may try again."""
        try:
            if unfit is not None:
                raise unfit
            op.result(answer)  # an error answer: ControllerError, or an unknown status
        except P.ControllerError as refused:
            raise refused.for_model(known_model(self))  # the detected model's signal numbers
        except P.ProtocolError as garbled:
            # Right id and service, unreadable content (a corrupted datagram). For a read it is
            # one failed attempt; for a write it is no confirmation at all.
            if unfit is None:
                self.stats.discarded_malformed += 1
            if op.kind is not Kind.READ:
                raise OutcomeUnknown(
                    f"{op.label}: the answer from {self.address} could not be understood "
                    f"({garbled}). The command may or may not have been executed; it was "
                    "NOT resent. Check the controller's state before trying again.",
                    op.label) from None
            if last:
                raise

    def _unanswered(self, op: Operation, attempts: int) -> Exception:
        """What no answer (on every attempt) means: Unreachable for a read, OutcomeUnknown for
        anything else."""
        timeout = self.config.timeout
        if op.kind is Kind.READ:
            return Unreachable(
                f"{op.label}: no answer from {self.address} after {attempts} attempt(s) of "
                f"{timeout:g} s. Check the address, the cable and that HSES is enabled.", op.label)
        return OutcomeUnknown(
            f"{op.label}: no answer from {self.address} within {timeout:g} s. The command may or "
            "may not have been executed; it was NOT resent. Check the controller's state before "
            "trying again.", op.label)

    async def _fitting(self, op: Operation, exchange, misfit: P.ProtocolError,
                       deadline: float) -> tuple[P.AnswerPacket, Any]:
        """The answer-fit check (issue 9, PROTOCOL.md §10): an answer with the right id and
        service whose size or shape does not fit the request (a plural count, a value width) is
        most likely a late copy of another request's answer: it is counted as late, never
        returned, and the request goes on waiting for its own answer until its deadline.
        ``_refit``'s (answer, value); ``_Garbled`` when only misfits came (a corrupted answer
        looks the same)."""
        while True:
            self.stats.discarded_late += 1
            remaining = deadline - time.perf_counter()
            if remaining <= 0:
                raise _Garbled(misfit)
            try:
                answer = await exchange.receive(remaining)
            except TimeoutError:
                raise _Garbled(misfit) from None
            try:
                return self._refit(op, answer)
            except P.ProtocolError as again:
                misfit = again

    async def _pause(self, seconds: float) -> None:
        """The wait between two attempts of a read (the blocking driver sleeps instead)."""
        await asyncio.sleep(seconds)

    async def gather(self, ops: Iterable[Operation]) -> list[Any]:
        """Execute several operations, overlapping them up to ``max_in_flight``; results in order."""
        return list(await asyncio.gather(*(self.execute(op) for op in ops)))

    # -- status, alarms, job ----------------------------------------------------------------------
    def read_status(self) -> "Awaitable[P.Status]":
        op = self._reads.get(_STATUS)
        if op is None:
            op = self._reads[_STATUS] = P.read_status()
        return self.execute(op)

    def read_alarm(self, slot: int) -> "Awaitable[P.Alarm]":
        return self.execute(P.read_alarm(slot, encoding=self.config.encoding))

    async def read_active_alarms(self) -> list[P.Alarm]:
        """The active alarms (slots 1-4, newest first); the first empty slot ends the list."""
        alarms: list[P.Alarm] = []
        for slot in range(1, 5):
            alarm = await self.read_alarm(slot)
            if alarm.code == 0:
                break
            alarms.append(alarm)
        return alarms

    async def read_alarm_history(self, category: "P.AlarmCategory | int" = 0,
                                 count: int = 10, detail: bool = False) -> list[P.Alarm]:
        """Up to ``count`` most recent entries of one history class; stops at the first empty one.

        ``detail=True`` reads them with their sub-code strings (0x30B), for controllers that have it
        (``ControllerInfo.supports("alarm_detail")``)."""
        try:
            category = P.AlarmCategory(category)
        except ValueError:
            raise P.InvalidRequest(f"alarm category {category!r}: use AlarmCategory (MAJOR, MINOR, "
                                   "USER_SYSTEM, USER, OFFLINE)") from None
        if not 1 <= count <= 100:
            raise P.InvalidRequest("an alarm history class holds 100 entries: count is 1-100")
        alarms: list[P.Alarm] = []
        for entry in range(1, count + 1):
            build = P.read_alarm_history_detail if detail else P.read_alarm_history
            alarm = await self.execute(build(category, entry, encoding=self.config.encoding))
            if alarm.code == 0:
                break
            alarms.append(alarm)
        return alarms

    def read_job(self, task: int = 0) -> "Awaitable[P.JobInfo]":
        return self.execute(P.read_job(task, encoding=self.config.encoding))

    # -- axes -------------------------------------------------------------------------------------
    def read_axis_config(self, group: str = "R1", cartesian: bool = False) -> "Awaitable[P.AxisConfig]":
        return self.execute(P.read_axis_config(group, cartesian))

    def read_position(self, group: str = "R1", cartesian: bool = False) -> "Awaitable[P.Position]":
        return self.execute(P.read_position(group, cartesian))

    def read_torque(self, group: str = "R1") -> "Awaitable[P.AxisValues]":
        return self.execute(P.read_torque(group))

    def read_position_error(self, group: str = "R1") -> "Awaitable[P.AxisValues]":
        return self.execute(P.read_position_error(group))

    # -- variables, I/O, registers ----------------------------------------------------------------
    def read_variable(self, var: "P.VarType | str", index: int) -> "Awaitable[Any]":
        key = ("variable", var, index, self.s_width)
        op = self._known(key) if type(index) is int else None
        if op is not None:
            return self.execute(op)
        var = _vartype(var)
        return self._remember(key, P.read_variable(var, index, s_width=self.s_width,
                                                  encoding=self.config.encoding,
                                                  limit=self._limit(var)))

    async def write_variable(self, var: "P.VarType | str", index: int, value: Any) -> None:
        var = _vartype(var)
        self.check_permitted(Kind.WRITE, f"write {var.name}{index}")
        await self.execute(P.write_variable(var, index, value, s_width=self.s_width,
                                            encoding=self.config.encoding,
                                            limit=self._limit(var)))

    def read_range(self, var: "P.VarType | str", start: int, count: int) -> "Awaitable[list]":
        """``count`` values from ``start``, in the fewest plural requests (PROTOCOL.md §6)."""
        s_width = self.s_width
        key = ("range", var, start, count, s_width)
        op = self._known(key) if type(start) is type(count) is int else None
        if op is not None:
            return self.execute(op)
        var = _vartype(var)
        limit = self._limit(var)
        if (1 < count <= var.max_plural(s_width) and not (count % 2 and var.even_counts)
                and 0 <= start and start + count <= (var.default_count if limit is None else limit)):
            # One datagram, as asked (what plan_plural_reads would say, without the plan).
            return self._remember(key, P.read_plural(var, start, count, s_width=s_width,
                                                     encoding=self.config.encoding, limit=limit))
        return self._read_range(var, start, count, s_width, limit)

    def _known(self, key: tuple) -> Operation | None:
        try:
            return self._reads.get(key)
        except TypeError:  # an unhashable argument: refused where the read is built
            return None

    def _remember(self, key: tuple, op: Operation) -> Any:
        """``execute(op)``, ``op`` kept as the read of ``key`` (a few hundred at most)."""
        reads = self._reads
        if len(reads) >= 512:
            reads.clear()
        try:
            reads[key] = op
        except TypeError:  # an unhashable argument: not kept
            pass
        return self.execute(op)

    async def _read_range(self, var: "P.VarType", start: int, count: int, s_width: int,
                          limit: int | None) -> list:
        encoding = self.config.encoding
        got: dict[int, Any] = {}
        plan = P.plan_plural_reads(var, start, count, limit, s_width=s_width)
        if var is P.VarType.IO and count % 2 and count > 1:
            # Widening an odd I/O count by a neighbour can run past the end of an I/O area, which
            # a controller refuses (A001, PROTOCOL.md §8), and the areas differ per model: the
            # even part goes in plural reads, the odd last byte alone (single reads always work).
            plan = P.plan_plural_reads(var, start, count - 1, limit, s_width=s_width)
            plan.append((start + count - 1, 1))
        if len(plan) == 1 and plan[0] == (start, count) and count > 1:  # one datagram, as asked
            return await self.execute(P.read_plural(var, start, count, s_width=s_width,
                                                    encoding=encoding, limit=limit))
        for first, n in plan:
            if n == 1:
                got[first] = await self.execute(P.read_variable(
                    var, first, s_width=s_width, encoding=encoding, limit=limit))
                continue
            values = await self.execute(P.read_plural(var, first, n, s_width=s_width,
                                                      encoding=encoding, limit=limit))
            got.update(zip(range(first, first + n), values))
        # A B/IO plan may be widened by one neighbour (even counts, §6): keep only what was asked.
        return [got[i] for i in range(start, start + count)]

    async def write_range(self, var: "P.VarType | str", start: int, values: Sequence) -> None:
        """Write consecutive values with plural writes.

        B and I/O plural counts must be even (§6): an odd tail element is written with a single
        write, never padded (padding would clobber the neighbour).
        """
        var = _vartype(var)
        values = list(values)
        if not values:
            return
        self.check_permitted(Kind.WRITE, f"write {var.name}{start}..")
        s_width, encoding, limit = self.s_width, self.config.encoding, self._limit(var)
        # A range split over several datagrams must not fail half-way at the table's end (a
        # half-applied edit): check its end against the known count (variable_counts or §7).
        end = start + len(values) - 1
        if end >= (limit or var.default_count):
            raise P.InvalidRequest(
                f"{P.Address(var, start)}..{P.Address(var, end)} goes past the end of {var.prefix} "
                f"({limit or var.default_count} on this controller; set variable_counts if the "
                "variable-extension option is used)")
        # Build every request first: a bad value anywhere refuses the whole range, nothing sent.
        ops: list[Operation] = []
        step = var.max_plural(s_width)
        even = var.even_counts
        i = 0
        while i < len(values):
            n = min(step, len(values) - i)
            if even and n % 2:
                n -= 1
            if n <= 1:
                n = 1
                ops.append(P.write_variable(var, start + i, values[i], s_width=s_width,
                                            encoding=encoding, limit=limit))
                i += 1
                continue
            ops.append(P.write_plural(var, start + i, values[i:i + n], s_width=s_width,
                                      encoding=encoding, limit=limit))
            i += n
        for op in ops:
            await self.execute(op)

    def _limit(self, var: P.VarType) -> int | None:
        counts = self.config.variable_counts
        if not counts:
            return None
        return counts.get(var, counts.get(var.name))

    def read_io(self, byte: int) -> "Awaitable[int]":
        return self.read_variable(P.VarType.IO, byte)

    async def write_io(self, byte: int, value: int) -> None:
        await self.write_variable(P.VarType.IO, byte, value)

    def read_register(self, n: int) -> "Awaitable[int]":
        return self.read_variable(P.VarType.M, n)

    async def write_register(self, n: int, value: int) -> None:
        await self.write_variable(P.VarType.M, n, value)

    # -- system -----------------------------------------------------------------------------------
    def read_system_info(self, instance: int = 11) -> "Awaitable[P.SystemInfo]":
        return self.execute(P.read_system_info(instance, encoding=self.config.encoding))

    def read_management_time(self, instance: int = 1) -> "Awaitable[P.ManagementTime]":
        return self.execute(P.read_management_time(instance, encoding=self.config.encoding))

    def read_encoder_temperature(self, group: str = "R1") -> "Awaitable[P.AxisValues]":
        return self.execute(P.read_encoder_temperature(group))

    def read_converter_temperature(self, board: int = 1) -> "Awaitable[P.ConverterTemperature]":
        return self.execute(P.read_converter_temperature(board))

    def read_regen_power(self) -> "Awaitable[P.RegenPower]":
        return self.execute(P.read_regen_power())

    # -- control (Kind.CONTROL: sent once, never resent) ------------------------------------------
    async def alarm_reset(self) -> None:
        await self.execute(P.alarm_reset())

    async def error_cancel(self) -> None:
        await self.execute(P.error_cancel())

    async def set_hold(self, on: bool) -> None:
        await self.execute(P.set_hold(on))

    async def set_servo(self, on: bool) -> None:
        await self.execute(P.set_servo(on))

    async def set_cycle(self, cycle: "P.Cycle | int | str") -> None:
        """STEP / 1 CYCLE / AUTO; also accepts "step", "one", "auto"."""
        if isinstance(cycle, str):
            key = cycle.strip().lower().replace(" ", "").replace("-", "").replace("_", "")
            names = {"step": 1, "one": 2, "onecycle": 2, "1cycle": 2, "cycle": 2, "auto": 3,
                     "continuous": 3}
            if key not in names:
                raise P.InvalidRequest(f"cycle {cycle!r}: use step, one or auto")
            cycle = names[key]
        await self.execute(P.set_cycle(cycle))

    async def select_job(self, name: str, line: int = 0) -> None:
        await self.execute(P.select_job(name, line, encoding=self.config.encoding))

    async def start_job(self) -> None:
        await self.execute(P.start_job())

    async def show_message(self, text: str) -> None:
        await self.execute(P.show_message(text, encoding=self.config.encoding))

    # -- detection --------------------------------------------------------------------------------
    async def detect(self) -> "_detect.ControllerInfo":
        """Probe model, software version, S width, axis names; cached in ``self.info``."""
        self.info = await _detect.detect(self)
        return self.info

    # -- files (port 10041; serialised against each other) ----------------------------------------
    def _file_channel(self) -> Channel:
        if self._file is None:
            raise RuntimeError("the client is not open (use 'async with client' or open())")
        return self._file

    def cancel_transfer(self, reason: str = "cancelled by the operator") -> bool:
        """End the file transfer under way (list, download, upload) with TransferCancelled.

        Safe to call from any callback on the loop (a key binding). Nothing partial is saved, the
        request id is retired and the client stays usable. False when no transfer was running.
        Cancelling the task that awaits the transfer does the same cleanup (CancelledError).
        """
        transfer = self._transfer
        return transfer is not None and transfer.cancel(reason)

    @property
    def transferring(self) -> bool:
        """True while a file transfer is under way."""
        return self._transfer is not None

    async def list_files(self, pattern: str = "*.JBI") -> "_files.FileListing":
        """Names matching ``pattern``; hostile names are skipped and listed in ``.refused``."""
        async with self._file_lock:
            return await _files.list_files(self, pattern)

    # read_file, download and upload return the files module's own coroutine, which takes the
    # file lock itself: one coroutine per file, not one per layer (a small job file is one
    # block and pays each layer per round trip: bench 4). Nothing runs before it is awaited.
    def read_file(self, name: str, progress: Progress | None = None) -> Awaitable[bytes]:
        """The whole content of one controller file (in memory)."""
        return _files.read_file(self, name, progress, self._file_lock)

    def download(self, name: str, dest: "str | Path", progress: Progress | None = None,
                 overwrite: bool = False) -> Awaitable[Path]:
        """Save a controller file into folder or file ``dest``; atomic, never a partial file."""
        return _files.download(self, name, dest, progress, overwrite, self._file_lock)

    async def download_cmos_backup(self, dest: "str | Path", progress: Progress | None = None,
                                   overwrite: bool = False,
                                   first_block_timeout: float = 120.0) -> Path:
        """Save the batch CMOS backup (/SPDRV/CMOSBK.BIN) as CMOSBK.BIN in folder/file ``dest``.

        A read, but sent once: every request makes the controller build a new backup.
        """
        async with self._file_lock:
            return await _files.download_cmos_backup(self, Path(dest), progress, overwrite,
                                                     first_block_timeout)

    def upload(self, local_path: "str | Path", name: str | None = None,
               progress: Progress | None = None) -> Awaitable[str]:
        """Load a local file into the controller (a write). Returns the name it was stored as."""
        return _files.upload(self, local_path, name, progress, self._file_lock)

    async def delete(self, name: str) -> None:
        """Delete a controller file (a write: sent once, OutcomeUnknown on timeout)."""
        self.check_permitted(Kind.WRITE, f"delete {name}")
        async with self._file_lock:
            await _files.delete(self, name)
