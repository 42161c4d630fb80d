"""A local copy of a controller's files, per controller and file, in the user cache folder.

HSES's file list gives names only (PROTOCOL.md §9.4: no size, no date), so a change is seen by
the content: each copy is stored with its sha256, and a download that hashes differently replaces
it. The cache is a fallback and a head start, never a reason to fail: a cache that cannot be read
or written is reported and otherwise ignored.
"""

from __future__ import annotations

import hashlib
import json
import re
import time
from dataclasses import dataclass
from pathlib import Path

APP_NAME = "hses-tui"
_UNSAFE = re.compile(r"[^A-Za-z0-9._-]")


def default_root() -> Path:
    import platformdirs
    return platformdirs.user_cache_path(APP_NAME) / "controllers"


def controller_key(host: str, port: int) -> str:
    """A folder name for one controller: ``192.168.10.31_10040`` (anything unsafe becomes ``_``)."""
    return _UNSAFE.sub("_", f"{host}_{port}") or "_"


@dataclass(frozen=True)
class CachedFile:
    name: str
    data: bytes
    sha256: str
    fetched: float  # time.time() of the download

    @property
    def fetched_text(self) -> str:
        return time.strftime("%Y-%m-%d %H:%M", time.localtime(self.fetched))


class ControllerFiles:
    """The cached files of one controller: ``get(name)``, ``put(name, data)``."""

    def __init__(self, key: str, root: Path | None = None) -> None:
        self.key = key
        self.folder = (root or default_root()) / key

    @classmethod
    def of(cls, host: str, port: int, root: Path | None = None) -> "ControllerFiles":
        return cls(controller_key(host, port), root)

    def _paths(self, name: str) -> tuple[Path, Path]:
        safe = _UNSAFE.sub("_", name.upper())
        return self.folder / safe, self.folder / f"{safe}.json"

    def get(self, name: str) -> CachedFile | None:
        """The cached copy, or None if there is none or it does not match its recorded hash."""
        data_path, meta_path = self._paths(name)
        try:
            meta = json.loads(meta_path.read_text(encoding="utf-8"))
            data = data_path.read_bytes()
            digest, fetched = str(meta["sha256"]), float(meta["fetched"])
        except (OSError, ValueError, KeyError, TypeError):
            return None
        if hashlib.sha256(data).hexdigest() != digest:
            return None  # a torn or edited copy is not trusted
        return CachedFile(name, data, digest, fetched)

    def put(self, name: str, data: bytes, fetched: float | None = None) -> CachedFile:
        """Store a copy (atomically: data first, then the record that vouches for it).
        Raises OSError / LocalFileError if the folder cannot be written; callers report it."""
        from hses_tui.client.files import write_atomically
        data_path, meta_path = self._paths(name)
        self.folder.mkdir(parents=True, exist_ok=True)
        entry = CachedFile(name, bytes(data), hashlib.sha256(data).hexdigest(),
                           time.time() if fetched is None else fetched)
        write_atomically(data_path, entry.data, overwrite=True)
        record = {"name": name, "sha256": entry.sha256, "fetched": entry.fetched, "size": len(data)}
        write_atomically(meta_path, json.dumps(record).encode("utf-8"), overwrite=True)
        return entry
