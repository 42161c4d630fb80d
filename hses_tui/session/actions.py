"""What the operator changes, without a UI: permission first, one attempt (never resent: a lost
answer is "outcome unknown", PROTOCOL.md §10), an audit line, and the result in words.

The confirmations are the UI's (tui/operator.py asks, then calls these). Work is held in one slot
per kind (``Slots``): a file transfer on the file port does not block a control command, a
control command does not block a variable write's slot, and reads are never blocked at all.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Awaitable, Callable

from hses_tui.client import NotPermitted, OutcomeUnknown
from hses_tui.protocol import ControllerError, HSESError, InvalidRequest, check_file_name

from .words import explain

if TYPE_CHECKING:
    from .session import ControllerSession

__all__ = ["KINDS", "Outcome", "Slots", "OperatorActions", "result_of"]

#: The kinds of work, one slot each: control commands, variable / I/O writes, file-port work.
KINDS = ("control", "write", "file")


def result_of(error: BaseException) -> str:
    """The audit's short result for a failed attempt."""
    if isinstance(error, OutcomeUnknown) or getattr(error, "outcome_unknown", False):
        return "outcome unknown (no answer; not resent)"
    if isinstance(error, ControllerError):
        return f"refused: {error.meaning} ({error.code_text})"
    if isinstance(error, NotPermitted):
        return "not permitted (not armed); nothing sent"
    if isinstance(error, InvalidRequest):
        return f"invalid: {error}; nothing sent"
    return f"failed: {error}"


@dataclass(frozen=True)
class Outcome:
    """How an action ended. ``done``: the controller confirmed it; ``unknown``: sent once, no
    answer (not resent). ``text`` is what to tell the operator, ``title`` / ``severity`` how."""

    what: str
    done: bool
    text: str
    title: str = ""
    severity: str = "information"  # "information", "warning", "error" (Textual's words, plain str)
    unknown: bool = False
    value: Any = None  # what an action produced: the downloaded path, the stored name...

    @classmethod
    def failed(cls, error: BaseException, what: str) -> "Outcome":
        unknown = isinstance(error, OutcomeUnknown) or bool(getattr(error, "outcome_unknown", False))
        return cls(what, False, explain(error, what), "Outcome unknown" if unknown else "Not done", "error",
                   unknown=unknown)


class Slots:
    """One slot per kind of work; ``take`` says whether it was free."""

    def __init__(self) -> None:
        self._held: dict[str, str] = {}

    def take(self, kind: str, what: str) -> bool:
        if kind not in KINDS:
            raise ValueError(f"unknown kind of work {kind!r}")
        if kind in self._held:
            return False
        self._held[kind] = what
        return True

    def give(self, kind: str) -> None:
        self._held.pop(kind, None)

    def held(self, kind: str) -> str:
        """What holds ``kind`` ("download MASTER.JBI"), or ""."""
        return self._held.get(kind, "")

    @property
    def any(self) -> str:
        """Something in progress (any kind), or "" when idle."""
        return next(iter(self._held.values()), "")


class OperatorActions:
    """The session's writes, control commands and file work. ``same`` / ``show`` compare and print
    values (the TUI passes its own: text by its bytes, positions in units)."""

    def __init__(self, session: "ControllerSession",
                 same: Callable[[Any, Any], bool] = lambda a, b: a == b,
                 show: Callable[[Any], str] = str) -> None:
        self.session = session
        self.same = same
        self.show = show

    @property
    def client(self) -> Any:
        if self.session.client is None:
            raise NotPermitted("this session has no controller connection (a replay?); nothing was sent")
        return self.session.client

    # ------------------------------------------------------------------ permissions
    def armed(self, kind: str) -> bool:
        """``kind``: "writes" or "control"."""
        client = self.session.client
        return client is not None and bool(getattr(client.permissions, kind))

    def refusal(self, kind: str, what: str) -> str:
        """"" when ``kind`` is armed; else what to tell the operator (and it is logged). Nothing is sent."""
        if self.armed(kind):
            return ""
        flag = "--allow-writes" if kind == "writes" else "--allow-control"
        self.session.log("app", f"{what}: refused locally ({kind} not armed), nothing sent")
        return (f"{what}: refused, the app is read-only for {kind}. Start with {flag} or arm {kind} "
                "from the command palette (ctrl+p). Nothing was sent.")

    def arm(self, kind: str, on: bool) -> None:
        client = self.client
        setattr(client.permissions, kind, bool(on))
        self.session.log("app", f"{kind} armed for this session" if on else
                         f"{kind} disarmed: read-only again for {kind}")

    # ------------------------------------------------------------------ audit
    def audit(self, target: str, old: Any, new: Any, result: str, kind: str = "write") -> None:
        session = self.session
        if session.audit is not None:
            session.audit.record(target, old, new, result)
        session.log(kind, f"{target}: {self.show(old) if old is not None else '-'} -> "
                          f"{self.show(new) if new is not None else '-'}: {result}")

    # ------------------------------------------------------------------ control commands
    async def control(self, what: str, call: Callable[[], Awaitable[Any]], old: Any = None,
                      new: Any = None, command: str = "") -> Outcome:
        """Send a control command once; audit it (with ``command``, its number, e.g. "0x82
        instance 1": the Log and the audit file name it, the operator's words do not); say how it ended."""
        target = f"{what} ({command})" if command else what
        try:
            await call()
        except HSESError as error:
            self.audit(target, old, new, result_of(error), kind="control")
            return Outcome.failed(error, what)
        self.audit(target, old, new, "ok", kind="control")
        self.session.poll_now()
        return Outcome(what, True, f"{what}: done")

    # ------------------------------------------------------------------ writes
    async def write_checked(self, target: str, old: Any, new: Any, read: Callable[[], Awaitable[Any]],
                            write: Callable[[], Awaitable[Any]], expected: Any) -> Outcome:
        """Compare on confirm (re-read: if it changed meanwhile, do not write), write once, read back."""
        show = self.show
        try:
            current = await read()
        except HSESError as error:
            self.audit(target, old, new, "not written: " + result_of(error) + " (re-read failed)")
            return Outcome.failed(error, f"re-reading {target} before the write")
        if not self.same(current, old):
            self.audit(target, old, new, f"not written: changed meanwhile to {show(current)}")
            self.session.poll_now()
            return Outcome(target, False, f"{target} changed on the controller meanwhile ({show(old)} -> "
                           f"{show(current)}). Nothing was written; look at the new value and edit again.",
                           "Changed meanwhile", "warning")
        try:
            await write()
        except HSESError as error:
            self.audit(target, old, new, result_of(error))
            return Outcome.failed(error, f"write {target}")
        try:
            back = await read()
        except HSESError as error:
            self.audit(target, old, new, "written; read-back failed")
            return Outcome(target, True, f"{target} written (the controller answered), read-back failed: "
                           f"check before writing again. {explain(error)}", "", "warning")
        self.session.poll_now()
        if self.same(back, expected):
            self.audit(target, old, new, "ok (read back)")
            return Outcome(target, True, f"{target}: {show(old)} -> {show(back)} (read back)", "Written",
                           value=back)
        self.audit(target, old, new, f"written; read back {show(back)}")
        return Outcome(target, True, f"{target} written, but it reads back as {show(back)}, not {show(expected)}.",
                       "Read-back differs", "warning", value=back)

    # ------------------------------------------------------------------ files (file port)
    async def download(self, name: str, folder: Path, progress: Any = None, overwrite: bool = False) -> Outcome:
        what = f"download {name}"
        try:
            path = await self.client.download(name, folder, progress, overwrite=overwrite)
        except (HSESError, OSError, ValueError) as error:
            self.session.log("file", explain(error, what))
            return Outcome.failed(error, what)
        self.session.log("file", f"downloaded {name} -> {path}")
        return Outcome(what, True, f"{name} saved as {path}", "Downloaded", value=path)

    async def upload(self, path: Path, name: str, progress: Any = None, exists: bool = False) -> Outcome:
        what = f"upload {name}"
        target = f"file {name}"
        size, digest = "?", "?"
        try:
            data = path.read_bytes()
            size, digest = str(len(data)), hashlib.sha256(data).hexdigest()[:16]
            stored = await self.client.upload(path, name, progress)
        except (HSESError, OSError) as error:
            self.audit(target, "existed" if exists else None, f"{size} bytes sha256 {digest}", result_of(error))
            return Outcome.failed(error, what)
        self.audit(target, "existed" if exists else None, f"{size} bytes sha256 {digest}", "ok")
        return Outcome(what, True, f"{path.name} loaded as {stored}", "Uploaded", value=stored)

    async def delete(self, name: str) -> Outcome:
        what = f"delete {name}"
        try:
            await self.client.delete(name)
        except HSESError as error:
            self.audit(f"file {name}", "existed", "deleted", result_of(error))
            return Outcome.failed(error, what)
        self.audit(f"file {name}", "existed", "deleted", "ok")
        return Outcome(what, True, f"{name} deleted")

    @staticmethod
    def local_name(name: str) -> str:
        """The name a download gets locally (the name check refuses unsafe ones: InvalidRequest)."""
        return check_file_name(name)
