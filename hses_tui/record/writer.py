"""Writing a recording: gzip'd JSON lines, flushed every few seconds, one gzip member per snapshot.

Why this format (docs/ARCHITECTURE.md, "Recordings"): a round that changed little is a short JSON
line, and gzip makes the repeats between lines nearly free. A sync flush every ``flush_s`` seconds
puts everything written so far on disk as complete deflate blocks, so a process killed with
SIGKILL, a power cut or a full disk loses at most the last ``flush_s`` seconds, and the file reads
up to that point (reader.py decodes a cut-off member as far as it goes). Each snapshot starts a new
gzip member: `zcat` reads the file as one stream, and a damaged member costs one snapshot period.

When the file reaches ``max_bytes`` it is rotated like a log: FILE -> FILE.1 -> ... -> FILE.keep
(the oldest is removed); every file starts with its own header and a full snapshot.
"""

from __future__ import annotations

import json
import os
import time
import zlib
from pathlib import Path
from typing import Any, Callable

from hses_tui.jsonsafe import finite

FORMAT = "hses-tui recording"
VERSION = 1
#: Seconds between sync flushes when the caller gives none: at most this much is lost to a crash.
#: Settable so that a test of a recorder process need not wait 2 s a flush (issue 14: the suite).
FLUSH_S = 2.0


class RecordingError(Exception):
    """The recording could not be written (disk full, folder read-only, file exists)."""


class RecordingWriter:
    """Appends rounds to FILE. ``write(record)``: one JSON object; ``snapshot`` records start a
    new gzip member. Everything before the last flush survives a crash."""

    def __init__(self, path: "str | os.PathLike[str]", header: dict[str, Any], *,
                 flush_s: float | None = None, max_bytes: int = 64 * 1024 * 1024, keep: int = 3,
                 overwrite: bool = False, clock: Callable[[], float] = time.monotonic) -> None:
        self.path = Path(path)
        flush_s = FLUSH_S if flush_s is None else flush_s
        if max_bytes < 4096 or keep < 0 or flush_s <= 0:
            raise ValueError("max_bytes >= 4096, keep >= 0 and flush_s > 0")
        self.header = {"format": FORMAT, "version": VERSION, **header}
        self.flush_s, self.max_bytes, self.keep = flush_s, max_bytes, keep
        self.clock = clock
        self.bytes_written = 0  # compressed, all files of this recording
        self.records = 0
        self.rotations = 0
        self.last_flushed_t: float | None = None  # recorded time of the last record on disk
        self._file: Any = None
        self._zip: Any = None
        self._pending_t: float | None = None
        self._dirty = False  # written since the last flush
        self._next_flush = 0.0
        self._open(overwrite)

    @property
    def closed(self) -> bool:
        return self._file is None

    # ------------------------------------------------------------------ files
    def _open(self, overwrite: bool) -> None:
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._file = open(self.path, "wb" if overwrite else "xb")
        except FileExistsError:
            raise RecordingError(f"{self.path} exists; choose another file name (a recording is "
                                 "never overwritten)") from None
        except OSError as exc:
            raise RecordingError(f"cannot create {self.path}: {exc.strerror or exc}") from None
        self._zip = None
        self._put(self.header)
        self.flush()  # a recording killed at once is still recognisable as one

    def _rotate(self) -> None:
        self._close_file()
        try:
            if self.keep == 0:
                self.path.unlink()
            else:
                oldest = self.path.with_name(f"{self.path.name}.{self.keep}")
                oldest.unlink(missing_ok=True)
                for n in range(self.keep - 1, 0, -1):
                    older = self.path.with_name(f"{self.path.name}.{n}")
                    if older.exists():
                        older.rename(self.path.with_name(f"{self.path.name}.{n + 1}"))
                self.path.rename(self.path.with_name(f"{self.path.name}.1"))
        except OSError as exc:
            raise RecordingError(f"cannot rotate {self.path}: {exc.strerror or exc}") from None
        self.rotations += 1
        self._open(overwrite=False)

    def _close_file(self) -> None:
        if self._file is None:
            return
        try:
            self._end_member()
            self._sync()
        finally:
            self._file.close()
            self._file = None

    # ------------------------------------------------------------------ writing
    def _raw(self, data: bytes) -> None:
        if not data:
            return
        try:
            self._file.write(data)
        except OSError as exc:
            raise RecordingError(self._lost(exc)) from None
        self.bytes_written += len(data)

    def _lost(self, exc: OSError) -> str:
        kept = "" if self.last_flushed_t is None else (
            " up to " + time.strftime("%H:%M:%S", time.localtime(self.last_flushed_t)))
        return (f"recording stopped: cannot write {self.path}: {exc.strerror or exc}. The file "
                f"holds the rounds{kept or ' flushed so far'}; free space or choose another folder.")

    def _put(self, record: dict[str, Any]) -> None:
        if self._zip is None:  # a new gzip member
            self._zip = zlib.compressobj(6, zlib.DEFLATED, 31)
        try:  # strict JSON, so that jq and every other reader take the file
            line = json.dumps(record, ensure_ascii=False, separators=(",", ":"), allow_nan=False) + "\n"
        except ValueError:
            line = json.dumps(finite(record), ensure_ascii=False, separators=(",", ":")) + "\n"
        self._raw(self._zip.compress(line.encode("utf-8")))
        self.records += 1
        self._dirty = True

    def _end_member(self) -> None:
        if self._zip is not None:
            self._raw(self._zip.flush(zlib.Z_FINISH))
            self._zip = None

    def _sync(self) -> None:
        try:
            self._file.flush()
            os.fsync(self._file.fileno())
        except OSError as exc:
            raise RecordingError(self._lost(exc)) from None
        self.last_flushed_t = self._pending_t

    def write(self, record: dict[str, Any], *, snapshot: bool = False) -> None:
        """Append one record (``{"t": epoch seconds, ...}``); a snapshot starts a new member and,
        when the file is full, a new file."""
        if self._file is None:
            raise RecordingError(f"{self.path} is closed")
        if snapshot:
            self._end_member()
            if self._file.tell() >= self.max_bytes:
                self._rotate()
        self._put(record)
        self._pending_t = record.get("t", self._pending_t)
        self.tick()

    def tick(self) -> None:
        """Flush if something waits and ``flush_s`` has passed: called every round, written or
        not, so a burst of changes followed by a quiet cell is on disk ``flush_s`` later, not at
        the next snapshot."""
        if self._dirty and self._file is not None and self.clock() >= self._next_flush:
            self.flush()

    def flush(self) -> None:
        """Everything written so far to disk as complete deflate blocks (readable after a crash)."""
        if self._file is None:
            return
        if self._zip is not None:
            self._raw(self._zip.flush(zlib.Z_SYNC_FLUSH))
        self._sync()
        self._dirty = False
        self._next_flush = self.clock() + self.flush_s

    def close(self, end: dict[str, Any] | None = None) -> None:
        """Write the end record (why the recording stopped) and close the gzip member."""
        if self._file is None:
            return
        try:
            if end is not None:
                self._put(end)
                self._pending_t = end.get("t", self._pending_t)
        finally:
            self._close_file()

    def abandon(self) -> None:
        """Close after a write error without writing more (what is on disk stays readable)."""
        if self._file is not None:
            try:
                self._file.close()
            except OSError:
                pass
            self._file = None
            self._zip = None


__all__ = ["FORMAT", "VERSION", "RecordingError", "RecordingWriter"]
