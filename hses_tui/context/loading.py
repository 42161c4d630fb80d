"""Load a controller's names: its own files over the file port, else the cache, else a local file.

Per file (IONAME.DAT, EXIONAME.DAT, VARNAME.DAT):
- on the controller and downloaded: parsed, cached (``changed`` says the content differs from the
  cached copy: the screens refresh their names);
- on the controller's list but unreadable, or the list itself failed: the cached copy, marked as such;
- not on the controller (or no cached copy): the local file named in the config (``names_file``:
  one file in the same format, or a folder holding copies, such as a backup folder);
- otherwise no names: the bare address is shown.
Nothing here raises for a network, controller or file problem: each outcome says what happened.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from hses_tui.protocol import HSESError

from .cache import ControllerFiles
from .ionames import parse_ioname
from .jobs import JobListing, parse_job
from .names import Names
from .varnames import parse_varname

if TYPE_CHECKING:
    from hses_tui.client import HSESClient

NAME_FILES = ("IONAME.DAT", "EXIONAME.DAT", "VARNAME.DAT")


@dataclass
class FileOutcome:
    """Where one name file's names came from: source is controller, cache, local or none."""

    file: str
    source: str
    detail: str
    count: int = 0
    changed: bool = False
    sha256: str | None = None
    warnings: list[str] = field(default_factory=list)
    confirmed: bool = False  # the controller answered for this file: downloaded, or not on its list

    def as_dict(self) -> dict:
        return {"file": self.file, "source": self.source, "detail": self.detail,
                "names": self.count, "changed": self.changed, "sha256": self.sha256,
                "confirmed": self.confirmed, "warnings": list(self.warnings)}


@dataclass
class NamesReport:
    names: Names
    files: list[FileOutcome]

    @property
    def fresh(self) -> bool:
        """Every file came from the controller just now (or the controller has none of it)."""
        return all(f.confirmed for f in self.files)

    @property
    def changed(self) -> bool:
        return any(f.changed for f in self.files)

    def summary(self) -> str:
        """One line for a status line or stderr: ``names: IONAME.DAT controller, VARNAME.DAT cache
        (2026-12-14 21:40)``."""
        return "names: " + ", ".join(f"{f.file} {f.source}" + (
            f" ({f.detail})" if f.source != "controller" else "") for f in self.files)


def parse_names(file: str, data: bytes, encoding: str) -> tuple[Names, list[str]]:
    """The names in one file's content; VARNAME.DAT by its sections, the others as I/O names."""
    if file.upper() == "VARNAME.DAT":
        parsed = parse_varname(data, encoding)
        return Names(variables=parsed.variables), parsed.warnings
    io = parse_ioname(data, encoding)
    return Names(signals=io.signals), io.warnings


def _local_copy(local: Path, file: str) -> Path | None:
    """``local`` itself (one file holding any of the sections), or the file of that name in a folder."""
    try:
        if local.is_dir():
            return next((c for c in local.iterdir() if c.name.upper() == file and c.is_file()), None)
        return local if local.is_file() else None
    except OSError:
        return None


def _from_local(file: str, local: Path | None, encoding: str, why: str) -> tuple[Names, FileOutcome]:
    if local is None:
        return Names(), FileOutcome(file, "none", why)
    path = _local_copy(local, file)
    if path is None:
        return Names(), FileOutcome(file, "none", f"{why}; no {file} in {local}")
    try:
        data = path.read_bytes()
    except OSError as exc:
        return Names(), FileOutcome(file, "none", f"{why}; cannot read {path}: {exc.strerror or exc}")
    names, warnings = parse_names(file, data, encoding)
    return names, FileOutcome(file, "local", f"{why}; from {path}", len(names),
                              sha256=hashlib.sha256(data).hexdigest(), warnings=warnings)


def _from_cache(file: str, cache: ControllerFiles | None, local: Path | None, encoding: str,
                why: str) -> tuple[Names, FileOutcome]:
    cached = cache.get(file) if cache else None
    if cached is None:
        return _from_local(file, local, encoding, why)
    names, warnings = parse_names(file, cached.data, encoding)
    return names, FileOutcome(file, "cache", f"copy of {cached.fetched_text}; {why}", len(names),
                              sha256=cached.sha256, warnings=warnings)


def cached_names(cache: ControllerFiles | None, local: Path | None = None,
                 encoding: str = "cp932") -> NamesReport:
    """What is known without the network: for a screen to show until ``load_names`` ends."""
    parts, outcomes = [], []
    for file in NAME_FILES:
        names, outcome = _from_cache(file, cache, local, encoding, "not checked with the controller yet")
        parts.append(names)
        outcomes.append(outcome)
    return NamesReport(Names.combine(parts, _source(outcomes)), outcomes)


async def load_names(client: "HSESClient", cache: ControllerFiles | None = None,
                     local: Path | None = None) -> NamesReport:
    """Download and parse the name files (reads only: a list and up to three downloads)."""
    encoding = client.config.encoding
    listed: set[str] | None = None
    why = ""
    try:
        listed = {n.upper() for n in await client.list_files("*.DAT")}
    except HSESError as exc:
        why = f"the file list failed: {exc}"
    parts, outcomes = [], []
    for file in NAME_FILES:
        if listed is None:
            names, outcome = _from_cache(file, cache, local, encoding, why)
        elif file not in listed:
            names, outcome = _from_local(file, local, encoding, "not on the controller")
            outcome.confirmed = True
        else:
            names, outcome = await _download(client, file, cache, local, encoding)
        parts.append(names)
        outcomes.append(outcome)
    return NamesReport(Names.combine(parts, _source(outcomes)), outcomes)


async def _download(client: "HSESClient", file: str, cache: ControllerFiles | None,
                    local: Path | None, encoding: str) -> tuple[Names, FileOutcome]:
    try:
        data = await client.read_file(file)
    except HSESError as exc:
        return _from_cache(file, cache, local, encoding, f"the download failed: {exc}")
    names, warnings = parse_names(file, data, encoding)
    digest = hashlib.sha256(data).hexdigest()
    outcome = FileOutcome(file, "controller", "downloaded", len(names), sha256=digest,
                          warnings=warnings, confirmed=True)
    _store(cache, file, data, outcome)
    return names, outcome


def _job_file(job: str) -> str:
    return job if job.upper().endswith(".JBI") else f"{job}.JBI"


def cached_job(cache: ControllerFiles | None, job: str, encoding: str = "cp932") -> JobListing | None:
    """The cached listing of a job (no network), or None: for a screen until ``load_job`` ends."""
    cached = cache.get(_job_file(job)) if cache else None
    return parse_job(cached.data, encoding) if cached else None


async def load_job(client: "HSESClient", cache: ControllerFiles | None,
                   job: str) -> tuple[JobListing | None, FileOutcome]:
    """A job's listing (a download: a read), cached by name; when the download fails, the cached
    copy marked as such (its ``///DATE`` is in the listing), else None."""
    file, encoding = _job_file(job), client.config.encoding
    try:
        data = await client.read_file(file)
    except HSESError as exc:
        cached = cache.get(file) if cache else None
        if cached is None:
            return None, FileOutcome(file, "none", f"the download failed: {exc}")
        listing = parse_job(cached.data, encoding)
        return listing, FileOutcome(file, "cache", f"copy of {cached.fetched_text}; the download "
                                    f"failed: {exc}", len(listing.lines), sha256=cached.sha256,
                                    warnings=listing.warnings)
    listing = parse_job(data, encoding)
    outcome = FileOutcome(file, "controller", "downloaded", len(listing.lines),
                          sha256=hashlib.sha256(data).hexdigest(), warnings=listing.warnings,
                          confirmed=True)
    _store(cache, file, data, outcome)
    return listing, outcome


def _store(cache: ControllerFiles | None, file: str, data: bytes, outcome: FileOutcome) -> None:
    if cache is None:
        return
    old = cache.get(file)
    outcome.changed = old is not None and old.sha256 != outcome.sha256
    if old is None or outcome.changed:
        try:
            cache.put(file, data)
        except (OSError, HSESError) as exc:
            outcome.warnings.append(f"not cached: {exc}")


def _source(outcomes: list[FileOutcome]) -> str:
    used = sorted({o.source for o in outcomes if o.count})
    return "+".join(used) or "none"
