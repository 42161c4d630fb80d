"""Reading a recording, also one that was cut off (SIGKILL, power cut, full disk, a copy in progress).

Each gzip member is decoded as far as its bytes go; a member without its end (the writer was
killed) still yields every line before the last sync flush. A damaged byte ends the reading
there: what came before is kept and ``damaged`` says so. An incomplete last line is dropped.
"""

from __future__ import annotations

import json
import os
import zlib
from bisect import bisect_right
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator

from .checks import checked, checked_header
from .writer import FORMAT


class NotARecording(Exception):
    """The file is not a recording (or unreadable from its first byte)."""


#: Decoded bytes read at most (a 64 MB part decodes to about 200 MB; a gzip bomb stops here).
MAX_DECODED = 1 << 30


def decompress_tolerant(data: bytes, limit: int = MAX_DECODED) -> tuple[bytes, str]:
    """(the decoded bytes, "" or why the rest could not be read)."""
    out: list[bytes] = []
    size = 0
    while data:
        inflater = zlib.decompressobj(31)
        try:
            chunk = inflater.decompress(data, limit - size + 1)
        except zlib.error as exc:
            return b"".join(out), f"damaged after {size} decoded bytes ({exc})"
        out.append(chunk)
        size += len(chunk)
        if size > limit:
            return b"".join(out)[:limit], f"larger than {limit >> 20} MB decoded; the rest was not read"
        if not inflater.eof:  # every byte given was used: the member has no end
            return b"".join(out), "cut off (the recording did not end cleanly)"
        data = inflater.unused_data
    return b"".join(out), ""


def iter_records(path: "str | os.PathLike[str]") -> tuple[list[dict[str, Any]], str]:
    """Every complete record of FILE, and "" or a note on how the file ends."""
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise NotARecording(f"cannot read {path}: {exc.strerror or exc}") from None
    if data[:2] != b"\x1f\x8b":
        raise NotARecording(f"{path} is not a hses-tui recording (not gzip)")
    text, note = decompress_tolerant(data)
    records: list[dict[str, Any]] = []
    lines = text.split(b"\n")
    if lines and lines[-1]:  # the last line has no end: written halfway
        note = note or "cut off in the middle of a line"
    for line in lines[:-1]:
        try:
            record = json.loads(line)
        except (ValueError, RecursionError):
            note = f"damaged line after record {len(records)}; the rest was not read"
            break
        if isinstance(record, dict):
            records.append(record)
    if not records or records[0].get("format") != FORMAT:
        raise NotARecording(f"{path} is not a hses-tui recording (no header)")
    return records, note


@dataclass
class Round:
    """One recorded round: its time, what changed (``None`` = not known), a snapshot or not."""

    t: float
    changes: dict[str, Any]
    snapshot: bool = False


@dataclass
class Recording:
    """A recording in memory: the header, the rounds in time order, and how the file ended."""

    path: Path
    header: dict[str, Any]
    rounds: list[Round] = field(default_factory=list)
    end: dict[str, Any] | None = None
    note: str = ""

    @classmethod
    def open(cls, path: "str | os.PathLike[str]") -> "Recording":
        records, note = iter_records(path)
        recording = cls(Path(path), checked_header(records[0]), note=note)
        bad = 0
        for record in records[1:]:
            if "format" in record:  # a second header: a file appended to; keep reading its rounds
                continue
            if "end" in record:
                recording.end = record
                continue
            t = record.pop("t", None)
            if isinstance(t, bool) or not isinstance(t, (int, float)) or not 0 <= t < 1e11:
                bad += 1
                continue
            snapshot = bool(record.pop("snap", False))
            if recording.rounds and t < recording.rounds[-1].t:
                continue  # the wall clock stepped back: keep the order of the file
            changes, failed = checked(record)  # a file from anywhere: every field checked
            bad += failed
            recording.rounds.append(Round(float(t), changes, snapshot))
        if bad:
            recording.note = "; ".join(filter(None, [recording.note, f"{bad} recorded value(s) "
                                                     "were not valid and are shown as not known"]))
        if recording.end is None and not recording.note:
            recording.note = "no end record (cut off, or still being written)"
        recording._times = [r.t for r in recording.rounds]
        recording._snaps = [i for i, r in enumerate(recording.rounds) if r.snapshot]
        return recording

    # ------------------------------------------------------------------ time
    @property
    def silent_after(self) -> float:
        """Seconds without any record after which nothing is known: the recorder writes a
        snapshot every ``snapshot_s`` even when nothing changes, so a longer silence means it
        was not running (or not getting its rounds through)."""
        header = self.header
        return float(header.get("snapshot_s", 10.0)) + max(3 * float(header.get("interval", 0.5)), 2.0)

    def silent_at(self, t: float) -> bool:
        """True when ``t`` lies in such a silence (after the round in effect at ``t``)."""
        if not self.rounds:
            return True
        return t - self.rounds[self.index_at(t)].t > self.silent_after

    @property
    def start(self) -> float | None:
        return self.rounds[0].t if self.rounds else None

    @property
    def stop(self) -> float | None:
        return self.rounds[-1].t if self.rounds else None

    def index_at(self, t: float) -> int:
        """The round in effect at time ``t`` (the last one at or before it; 0 before the start)."""
        return max(0, bisect_right(self._times, t) - 1)

    def __len__(self) -> int:
        return len(self.rounds)

    # ------------------------------------------------------------------ state
    def state_at(self, index: int) -> dict[str, Any]:
        """Every field as it was after round ``index``: the last snapshot before it plus the
        changes since. A field never recorded is absent."""
        if not self.rounds:
            return {}
        index = min(max(index, 0), len(self.rounds) - 1)
        k = bisect_right(self._snaps, index) - 1
        first = self._snaps[k] if k >= 0 else 0
        state: dict[str, Any] = {}
        for r in self.rounds[first:index + 1]:
            apply(state, r.changes)
        return state

    def states(self, first: int = 0, last: int | None = None) -> Iterator[tuple[Round, dict[str, Any]]]:
        """(round, state after it) for rounds ``first``..``last`` in order, cheaply."""
        if not self.rounds:
            return
        last = len(self.rounds) - 1 if last is None else min(last, len(self.rounds) - 1)
        state = self.state_at(first)
        yield self.rounds[first], state
        for r in self.rounds[first + 1:last + 1]:
            if r.snapshot:
                state = {}
            state = dict(state)
            apply(state, r.changes)
            yield r, state


def apply(state: dict[str, Any], changes: dict[str, Any]) -> None:
    """Apply one round's changes; watched values change one by one (``values`` is a delta too)."""
    for key, value in changes.items():
        if key == "values" and isinstance(value, dict) and isinstance(state.get("values"), dict):
            state["values"] = {**state["values"], **value}
        else:
            state[key] = value


__all__ = ["NotARecording", "Recording", "Round", "apply", "decompress_tolerant", "iter_records"]
