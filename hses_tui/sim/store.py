"""The controller's file store: name -> bytes, case-insensitive lookup, stored spelling preserved (§9.5)."""

from __future__ import annotations

from typing import Iterator


def _key(name: bytes) -> bytes:
    # bytes.upper() only touches ASCII letters, so Shift-JIS names are never mangled.
    return name.upper()


class FileStore:
    """Files by raw name bytes. ``str`` names are encoded with the pendant encoding."""

    def __init__(self, encoding: str = "cp932") -> None:
        self.encoding = encoding
        self._files: dict[bytes, tuple[bytes, bytes]] = {}  # key -> (stored name, content)

    def _raw(self, name: str | bytes) -> bytes:
        return name if isinstance(name, bytes) else name.encode(self.encoding)

    def put(self, name: str | bytes, data: bytes) -> None:
        """Store a file; an existing file of the same name (any case) keeps its spelling and place."""
        raw = self._raw(name)
        old = self._files.get(_key(raw))
        self._files[_key(raw)] = (old[0] if old else raw, bytes(data))

    def get(self, name: str | bytes) -> bytes | None:
        entry = self._files.get(_key(self._raw(name)))
        return entry[1] if entry else None

    def stored_name(self, name: str | bytes) -> bytes | None:
        entry = self._files.get(_key(self._raw(name)))
        return entry[0] if entry else None

    def delete(self, name: str | bytes) -> bool:
        return self._files.pop(_key(self._raw(name)), None) is not None

    def __contains__(self, name: object) -> bool:
        return isinstance(name, (str, bytes)) and _key(self._raw(name)) in self._files

    def __len__(self) -> int:
        return len(self._files)

    def __iter__(self) -> Iterator[bytes]:
        return (stored for stored, _ in self._files.values())

    def raw_names(self) -> list[bytes]:
        """Stored names in insertion order, as raw bytes."""
        return [stored for stored, _ in self._files.values()]

    def names(self) -> list[str]:
        """Stored names decoded for display (undecodable bytes replaced)."""
        return [n.decode(self.encoding, errors="replace") for n in self.raw_names()]

    def clear(self) -> None:
        self._files.clear()

    def match(self, pattern: bytes) -> list[bytes]:
        """Names matching a list pattern: ``*`` all, ``*.EXT`` by extension, else the exact name;
        case-insensitive (§9.4)."""
        pat = _key(pattern.strip())
        names = self.raw_names()
        if pat in (b"*", b"*.*"):
            return names
        if pat.startswith(b"*."):
            ext = pat[1:]
            return [n for n in names if _key(n).endswith(ext)]
        if pat.startswith(b"*"):
            return [n for n in names if _key(n).endswith(pat[1:])]
        if pat.endswith(b"*"):
            return [n for n in names if _key(n).startswith(pat[:-1])]
        return [n for n in names if _key(n) == pat]

    def jobs(self) -> list[bytes]:
        """Job names (stored spelling, no .JBI) of the job files in the store."""
        return [n[:-4] for n in self.raw_names() if _key(n).endswith(b".JBI")]
