"""``backup DIR``: every matching controller file into a folder, with a manifest of what is there.

The manifest is the backup's record: each file saved (name, size, sha256), each one that failed
and why, and, when the run was interrupted (ctrl-c, SIGTERM) or lost the controller, the files not
attempted. It is written on every way out, so it always says exactly what is on disk.

- A file that fails while the controller is still there is recorded and the backup goes on; when
  a file gets no answer at all, the file port is asked again (a list of that one name): only if
  that is unanswered too is the controller gone, and the rest is not attempted.
- A controller file named like the manifest (any case: a folder may be case-insensitive) is not
  saved, so that neither can replace the other; it is listed as failed with the reason.
- Without ``--overwrite`` a file already in the folder is kept, not downloaded again, and keeps
  the entry (sha256) the previous manifest gave it.
"""

from __future__ import annotations

import hashlib
import json
import sys
import time
from pathlib import Path
from typing import Any

from hses_tui import protocol as P
from hses_tui.client import HSESClient, LocalFileError, TransferError, Unreachable
from hses_tui.client.files import CMOS_BACKUP_NAME, check_writable, write_atomically

from .exits import EXIT_OK, EXIT_REFUSED, EXIT_UNREACHABLE, UsageError
from .output import Output, error, progress_reporter

MANIFEST = "MANIFEST.json"
# What one file's download may raise without the controller being gone.
FILE_FAILURES = (P.ControllerError, P.ProtocolError, P.InvalidRequest, TransferError)


def _sha256(path: Path) -> tuple[int, str]:
    digest = hashlib.sha256()
    size = 0
    with path.open("rb") as handle:
        for chunk in iter(lambda: handle.read(1 << 20), b""):
            digest.update(chunk)
            size += len(chunk)
    return size, digest.hexdigest()


def _is_interrupt(exc: BaseException) -> bool:
    """Ctrl-c / SIGTERM: a KeyboardInterrupt on the blocking driver, a CancelledError on an event
    loop (looked up only if asyncio is loaded: the CLI's blocking driver never loads it)."""
    aio = sys.modules.get("asyncio")
    return isinstance(exc, KeyboardInterrupt) or (aio is not None and isinstance(exc, aio.CancelledError))


def _previous_entries(folder: Path) -> dict[str, dict[str, Any]]:
    """The entries of the manifest already in ``folder`` (none if missing or unreadable)."""
    try:
        document = json.loads((folder / MANIFEST).read_text(encoding="utf-8"))
        files = document["files"]
        return {e["name"]: e for e in files if isinstance(e, dict) and isinstance(e.get("name"), str)}
    except (OSError, ValueError, KeyError, TypeError):
        return {}


class Backup:
    """One run's record: saved, kept, failed, not attempted; written as the manifest."""

    def __init__(self, client: HSESClient, folder: Path, args: Any) -> None:
        self.client = client
        self.folder = folder
        self.args = args
        self.previous = _previous_entries(folder)
        self.entries: list[dict[str, Any]] = []
        self.failed: list[dict[str, Any]] = []
        self.not_attempted = 0
        self.saved = self.kept = 0
        self.lost: Unreachable | None = None
        self.interrupted = False

    def fail(self, name: str, reason: str) -> None:
        self.failed.append({"name": name, "error": reason})
        error(f"{name}: {reason}")

    def record(self, name: str, path: Path) -> None:
        size, sha = _sha256(path)
        self.entries.append({"name": name, "size": size, "sha256": sha})
        self.saved += 1

    def keep(self, name: str, path: Path) -> None:
        """A file already in the folder, not overwritten: it keeps its entry from the last run,
        if it is still what that run saved; any other file there is not the controller's."""
        size, sha = _sha256(path)
        old = self.previous.get(name)
        if old is None or old.get("sha256") != sha or old.get("size") != size:
            why = "is not in the previous manifest" if old is None else "differs from the previous manifest"
            self.fail(name, f"{path} already exists and {why}; not overwritten (use --overwrite "
                      "to replace it)")
            return
        self.entries.append({**old, "kept": True})
        self.kept += 1

    async def one(self, name: str) -> None:
        if name.casefold() == MANIFEST.casefold():
            self.fail(name, f"not saved: it has the manifest's name ({MANIFEST}); fetch it with "
                      "'files get' into another folder")
            return
        target = self.folder / name
        if not self.args.overwrite and target.exists():
            self.keep(name, target)
            return
        try:
            path = await self.client.download(name, self.folder, overwrite=self.args.overwrite)
        except Unreachable as exc:
            self.fail(name, str(exc))
            if not await self.controller_answers():
                self.lost = exc
            return
        except FILE_FAILURES as exc:
            self.fail(name, str(exc))
            return
        self.record(name, path)

    async def controller_answers(self) -> bool:
        """After a file got no answer: is the file port still answering at all?"""
        try:
            await self.client.list_files(self.args.pattern)
        except Unreachable:
            return False
        except FILE_FAILURES:
            return True  # it answered, if only with a refusal
        return True

    async def cmos(self) -> None:
        target = self.folder / CMOS_BACKUP_NAME
        if not self.args.overwrite and target.exists():
            self.keep(CMOS_BACKUP_NAME, target)
            return
        with progress_reporter("CMOS backup", True) as progress:
            try:
                path = await self.client.download_cmos_backup(
                    self.folder, progress, self.args.overwrite, self.args.cmos_timeout)
            except (Unreachable, *FILE_FAILURES) as exc:
                self.fail(CMOS_BACKUP_NAME, str(exc))
                return
        self.record(CMOS_BACKUP_NAME, path)

    def skip_rest(self, names: list[str], why: str) -> str:
        """List every name not yet saved or failed as not attempted; returns the first."""
        done = {e["name"] for e in self.entries} | {f["name"] for f in self.failed}
        rest = [n for n in names if n not in done]
        self.failed += [{"name": n, "error": f"not attempted: {why}"} for n in rest]
        self.not_attempted = len(rest)
        return rest[0] if rest else ""

    def manifest(self, identity: dict[str, Any]) -> dict[str, Any]:
        document: dict[str, Any] = {
            "controller": identity, "time": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            "pattern": self.args.pattern, "files": self.entries, "failed": self.failed}
        if self.interrupted:
            document["interrupted"] = True
        return document

    def write(self, identity: dict[str, Any]) -> dict[str, Any]:
        document = self.manifest(identity)
        write_atomically(self.folder / MANIFEST,
                         json.dumps(document, indent=2, ensure_ascii=False).encode("utf-8"),
                         overwrite=True)
        return document

    def summary(self) -> str:
        kept = f", {self.kept} kept from before (not overwritten)" if self.kept else ""
        failed = len(self.failed) - self.not_attempted
        rest = f", {self.not_attempted} not attempted" if self.not_attempted else ""
        return (f"{self.saved} file(s) saved in {self.folder}{kept}, {failed} failed"
                f"{rest}; manifest {self.folder / MANIFEST}")


def _writable_folder(folder: Path) -> None:
    """Make the folder, and find one the user cannot write before anything is downloaded."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise LocalFileError(f"cannot create {folder}: {exc.strerror or exc}; choose a folder you "
                             "can write to. Nothing was downloaded.") from None
    check_writable(folder)


async def _identify(client: HSESClient, identity: dict[str, Any]) -> None:
    try:
        system = await client.read_system_info(11)
        identity.update(model=system.model.text, software_version=system.software_version.text)
    except (P.ControllerError, P.ProtocolError, Unreachable):
        pass  # the files are what matters; identity beyond the address is a bonus


async def cmd_backup(client: HSESClient, args, out: Output) -> int:
    if args.cmos and not args.cmos_timeout > 0:
        raise UsageError("--cmos-timeout must be a positive number of seconds")
    folder = Path(args.dir)
    _writable_folder(folder)
    listing = await client.list_files(args.pattern)
    run = Backup(client, folder, args)
    identity: dict[str, Any] = {"host": client.config.host, "port": client.config.robot_port,
                                "file_port": client.config.file_port}
    for name in listing.refused:
        run.fail(name, "refused: not a safe file name")
    names = list(listing) + ([CMOS_BACKUP_NAME] if args.cmos else [])
    current = ""
    try:
        with progress_reporter(f"backup {args.pattern}", True, unit="files") as progress:
            for number, name in enumerate(listing):
                if run.lost is not None:  # the controller is gone: do not wait out every file
                    break
                current = name
                if progress:
                    progress(number, len(listing), f"backup {name}")
                await run.one(name)
        if args.cmos and run.lost is None:
            current = CMOS_BACKUP_NAME
            await run.cmos()
        current = ""
        if run.lost is None:  # inside the try: a ctrl-c here still writes the manifest
            await _identify(client, identity)
    except BaseException as stop:
        if not _is_interrupt(stop):
            raise
        run.interrupted = True
        first = run.skip_rest(names, "the backup was interrupted")
        being = (f"; {current} was being downloaded and was not saved" if current
                 and current == first else "")
        try:
            run.write(identity)
        except LocalFileError as exc:
            error(f"backup interrupted: {run.saved} file(s) saved in {folder}{being}, but the "
                  f"manifest could not be written: {exc}")
            raise KeyboardInterrupt from None
        error(f"backup interrupted: {run.summary()}{being}. Every file in the manifest's "
              "'files' is complete in the folder; nothing partial was left.")
        raise
    if run.lost is not None:
        run.skip_rest(names, "the controller stopped answering")
    manifest = run.write(identity)
    if out.as_json:
        out.json(manifest)
    else:
        out.line(run.summary())
    if run.lost is not None:
        return EXIT_UNREACHABLE
    return EXIT_REFUSED if run.failed else EXIT_OK
