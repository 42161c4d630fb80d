"""Saving the app's watch list into its profile's ``watch = [...]`` in the config file (issue 11 §3).

The file is the operator's: only the ``watch`` line of ``[controllers.NAME]`` changes, every other
line (comments too) stays as it was. The new text is parsed back before it replaces the file, and
it replaces it whole (a temporary file renamed over it): a failed save leaves the old file, never
half a file. No textual, no rich (the exporter reads the same key).
"""

from __future__ import annotations

import json
import os
import re
import tempfile
import tomllib
from pathlib import Path
from typing import Sequence

from .config import ConfigError

_HEADER = re.compile(r"^\s*\[([^\[\]]+)\]\s*(#.*)?$")
_WATCH = re.compile(r"^\s*watch\s*=")


def _table_name(line: str) -> tuple[str, ...] | None:
    """``[controllers."cell 3"]`` -> ("controllers", "cell 3"); None for a line that is no header."""
    match = _HEADER.match(line)
    if not match:
        return None
    try:
        parsed = tomllib.loads(f"[{match.group(1)}]\n")
    except tomllib.TOMLDecodeError:
        return None
    keys: list[str] = []
    node: object = parsed
    while isinstance(node, dict) and len(node) == 1:
        key = next(iter(node))
        keys.append(key)
        node = node[key]
    return tuple(keys)


def _value_end(lines: list[str], start: int) -> int:
    """The line after the ``watch = [...]`` value that begins at ``start`` (an array may span lines)."""
    for end in range(start + 1, len(lines) + 1):
        try:
            tomllib.loads("".join(lines[start:end]))
            return end
        except tomllib.TOMLDecodeError:
            continue
    return start + 1


def with_watch(text: str, profile: str, items: Sequence[str]) -> str:
    """``text`` (a config file) with ``watch`` of ``[controllers.PROFILE]`` set to ``items``."""
    lines = text.splitlines(keepends=True)
    if lines and not lines[-1].endswith("\n"):
        lines[-1] += "\n"
    value = "watch = " + json.dumps(list(items), ensure_ascii=False) + "\n"  # a JSON string list is TOML
    header = next((i for i, line in enumerate(lines) if _table_name(line) == ("controllers", profile)), None)
    if header is None:
        raise ConfigError(f"there is no [controllers.{profile}] table to save the watch list in")
    end = next((i for i in range(header + 1, len(lines)) if _table_name(lines[i]) is not None), len(lines))
    for i in range(header + 1, end):
        if _WATCH.match(lines[i]):
            lines[i:_value_end(lines, i)] = [value]
            break
    else:
        lines.insert(header + 1, value)
    return "".join(lines)


def save_watch(path: Path, profile: str, items: Sequence[str]) -> None:
    """Write ``items`` as the profile's watch list; ConfigError saying what went wrong (and the
    file unchanged) otherwise."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise ConfigError(f"cannot read {path}: {error.strerror or error}") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{path} is not UTF-8 text; the watch list was not saved") from None
    new = with_watch(text, profile, items)
    try:
        saved = tomllib.loads(new)["controllers"][profile].get("watch")
    except (tomllib.TOMLDecodeError, KeyError, TypeError, AttributeError):
        saved = None
    if saved != list(items):
        raise ConfigError(f"{path}: the watch list could not be written into [controllers.{profile}] "
                          "without changing something else; edit its 'watch' line by hand")
    folder = path.parent
    try:
        handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", dir=folder)
        try:
            with os.fdopen(handle, "w", encoding="utf-8") as out:
                out.write(new)
            os.chmod(temporary, path.stat().st_mode & 0o777)
            os.replace(temporary, path)
        except BaseException:
            os.unlink(temporary)
            raise
    except OSError as error:
        raise ConfigError(f"cannot write {path}: {error.strerror or error}; the file is unchanged") from None
