"""The operator's file work on the file port: the list, download, upload, delete, and Esc to
cancel a transfer. The app asks (a yes/no for a local copy, a typed name to replace or delete a
controller's file); the session does it (hses_tui/session/actions.py: one attempt, never resent,
an audit line); nothing partial is kept (client/blocks.py). Mixed into HsesApp, typed against
shell.AppShell; the background's name files and job give way first (tui/context.py)."""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING, Any

from rich.text import Text
from textual import work

from hses_tui.client.errors import TransferCancelled
from hses_tui.context import inner_name
from hses_tui.protocol import HSESError, InvalidRequest, check_file_name, shown
from hses_tui.session import Outcome

from .screens.dialogs import Confirm, TypedConfirm
from .screens.picker import FilePicker
from .words import explain

if TYPE_CHECKING:
    from .shell import AppShell  # never app.py: it imports this module


def transfer_words(kind: str, name: str, outcome: Outcome, cancelled: bool) -> str:
    """The Files screen's line for a transfer that ended (``cancelled``: by the operator's Esc).

    A cancelled upload whose last block never went out left nothing on the controller (it stores
    a file only after its last block, PROTOCOL.md §9.3); once that block is out, nobody knows."""
    if outcome.done:
        return f"{kind}ed {name} -> {outcome.value}"
    if outcome.unknown:
        return (f"{kind} {name}: {'cancelled as the last block went out' if cancelled else 'no answer'}: "
                "the controller may or may not have stored it; r lists the files to check")
    if cancelled:
        return (f"download {name}: cancelled; nothing was saved" if kind == "download"
                else f"upload {name}: cancelled; nothing was left on the controller")
    return f"{kind} {name}: failed (nothing was {'saved' if kind == 'download' else 'stored'})"


class FileFlows:
    """The Files screen's actions and the palette's upload (see the module's docstring)."""

    #: The operator cancelled the transfer under way (Esc): its end is said as cancelled, not failed.
    _transfer_cancelled = False

    def _ended(self: "AppShell", kind: str, name: str, outcome: Outcome) -> None:
        cancelled, self._transfer_cancelled = self._transfer_cancelled and not outcome.done, False
        self.panel("files").transfer_finished(transfer_words(kind, name, outcome, cancelled))
        self._said(dataclasses.replace(outcome, title="Cancelled") if cancelled and not outcome.unknown
                   else outcome)

    @work(group="files", exclusive=True, exit_on_error=False)
    async def list_files(self: "AppShell", pattern: str) -> None:
        panel = self.panel("files")
        if self.client is None:
            return
        panel.show_problem(f"reading the list of {pattern} ...")
        try:
            async with self.context.operators(f"file list {pattern}") as work:  # before the background's name files
                names = await work.run(self.client.list_files(pattern))
        except TransferCancelled:  # Esc (the Log has the line): no "transfer failed" about it
            panel.show_problem(f"file list {pattern}: cancelled; r lists again")
            return
        except (HSESError, ValueError) as error:
            panel.show_problem(explain(error, f"file list {pattern}"))
            return
        panel.show_names(list(names), pattern)
        refused = getattr(names, "refused", ())
        if refused:
            self.notify(f"{len(refused)} file name(s) from the controller were unsafe and are not shown: "
                        + ", ".join(refused[:5]), severity="warning", markup=False)
            self.log_event("file", f"unsafe file names refused: {', '.join(refused)}")

    def action_cancel_transfer(self: "AppShell") -> None:
        """Esc: end the operator's file transfer under way; nothing partial is kept (client/
        blocks.py). The operator's file work waiting behind it never starts; the log names each.
        The app's own name files and job are not the operator's: Esc leaves them be (an operator
        leaving a screen would lose the names, tui/context.py)."""
        cancelled = self.context.cancel_operator_work()
        if cancelled:
            self._transfer_cancelled = True
        for line in cancelled:
            self.log_event("file", line)

    async def _on_port(self: "AppShell", what: str, action: Any, *args: Any, transfer: bool = True) -> Outcome:
        """``action``'s outcome, in its turn after the operator's file work before it (a list, a
        preview); cancelled while waiting (Esc): nothing was sent. A ``transfer`` is cancelled by
        Esc also in its turn before its first request (a delete, one request, never is)."""
        try:
            async with self.context.operators(what) as work:
                return await (work.run(action(*args)) if transfer else action(*args))
        except TransferCancelled as error:
            return Outcome.failed(error, what)

    def download_file(self: "AppShell", name: str) -> None:
        if self._claim("file", f"download {name}"):
            self._download(name)

    @work(group="transfer", exit_on_error=False)
    async def _download(self: "AppShell", name: str) -> None:
        try:
            panel = self.panel("files")  # inside: if it raises (not built, gone), the slot is given back
            folder = self.download_dir
            try:
                target = folder / check_file_name(name)
            except InvalidRequest as error:
                self._said(Outcome.failed(error, f"download {name}"))
                return
            overwrite = False
            if target.exists():
                body = Text(f"{target} exists already. Replace it with {name} from the controller?")
                # A local copy is ours to replace: yes / no (typed names stay for the controller's files).
                if not await self.push_screen_wait(Confirm("Overwrite local file?", body, "Overwrite",
                                                           cancelled=f"download {name}: cancelled, nothing saved",
                                                           kept="the local file is kept")):
                    return
                overwrite = True
            panel.transfer_started(f"download {name} (Esc cancels)", None)
            self._transfer_cancelled = False
            # The file's own path: a download folder that does not exist is said, not taken for
            # the file to write (client/files.target_path: a path that is no folder is the file).
            outcome = await self._on_port(f"download {name}", self.session.actions.download, name, target,
                                          panel.transfer_progress, overwrite)
            self._ended("download", name, outcome)
            if outcome.done:
                panel.local_copy_changed(name)
        finally:
            self.session.slots.give("file")

    def upload_file(self: "AppShell") -> None:
        if self._refuse("writes", "upload") or not self._claim("file", "upload"):
            return
        self._upload()

    @work(group="transfer", exit_on_error=False)
    async def _upload(self: "AppShell") -> None:
        try:
            await self._upload_flow()
        finally:
            self.session.slots.give("file")

    async def _upload_flow(self: "AppShell") -> None:
        panel = self.panel("files")
        path = await self.push_screen_wait(FilePicker(self.download_dir))
        if path is None:
            return
        try:
            name = check_file_name(path.name)
            size = path.stat().st_size
            encoding = getattr(getattr(self.client, "config", None), "encoding", "cp932")
            with path.open("rb") as source:  # the header alone: //NAME comes before //INST
                job = inner_name(name, source.read(4096), encoding)
        except (InvalidRequest, OSError) as error:
            self._said(Outcome.failed(error, f"upload {path.name}"))
            return
        names = {n.upper() for n in panel.all_names or panel.names}  # unfiltered
        exists = name.upper() in names
        replaces = exists
        body = Text(f"Load {path} ({size} bytes) into the controller as {name}.")
        if exists:
            body.append(f"\n{name} exists on the controller and will be replaced.")
        if job is not None:  # the controller may file it under the name inside (context.inner_name)
            body.append(f"\nIts //NAME line says {shown(job)}: the controller may store it as job "
                        f"{shown(job)}", style="bold")
            if f"{job}.JBI".upper() in names:
                replaces = True
                body.append(f", replacing {shown(job)}.JBI", style="bold")
            body.append(".", style="bold")
        if replaces:
            confirmed = await self.push_screen_wait(TypedConfirm("Overwrite controller file?", body, name,
                                                                 "Overwrite"))
        else:
            confirmed = await self.push_screen_wait(Confirm(f"Upload {name}?", body, "Upload"))
        if not confirmed:
            return
        panel.transfer_started(f"upload {name} (Esc cancels)", size)
        self._transfer_cancelled = False
        outcome = await self._on_port(f"upload {name}", self.session.actions.upload, path, name,
                                      panel.transfer_progress, exists)
        self._ended("upload", path.name if outcome.done else name, outcome)
        if outcome.done:
            self.list_files(panel.pattern)

    def delete_file(self: "AppShell", name: str) -> None:
        if self._refuse("writes", f"delete {name}") or not self._claim("file", f"delete {name}"):
            return
        self._delete(name)

    @work(group="operator", exit_on_error=False)
    async def _delete(self: "AppShell", name: str) -> None:
        try:
            body = Text(f"Delete {name} from {self.controller_name}? This cannot be undone.")
            if not await self.push_screen_wait(TypedConfirm(f"Delete {name}?", body, name, "Delete")):
                return
            outcome = await self._on_port(f"delete {name}", self.session.actions.delete, name, transfer=False)
            self._said(outcome)
            if outcome.done:
                self.list_files(self.panel("files").pattern)
        finally:
            self.session.slots.give("file")
