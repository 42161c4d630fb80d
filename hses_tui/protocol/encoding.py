"""The encoding of the controller's text fields (PROTOCOL.md §4.1): the pendant's language,
Shift-JIS on Japanese pendants, ASCII otherwise. Apart from ``text.py`` (the Text value and its
display) so that a command with no text in its answer (``hses-tui status``) creates neither
(issue 14, start-up); ``text.py`` exports both names too."""

from __future__ import annotations

import codecs

from .errors import InvalidRequest

DEFAULT_ENCODING = "cp932"  # Shift-JIS as Windows and the pendant use it (superset of shift_jis)


def check_encoding(encoding: str) -> str:
    """Return the canonical codec name, or raise InvalidRequest for an unknown one."""
    if encoding == DEFAULT_ENCODING:  # already its codec's name: no lookup, which would import
        return encoding               # the codec even where no text is read (`hses-tui status`)
    try:
        codec = codecs.lookup(encoding)
    except LookupError:
        raise InvalidRequest(f"unknown text encoding {encoding!r} (try cp932, ascii, latin-1, utf-8)") from None
    if not getattr(codec, "_is_text_encoding", True):  # rot13, base64, zlib: bytes<->bytes codecs
        raise InvalidRequest(f"{encoding!r} is not a text encoding (try cp932, ascii, latin-1, utf-8)")
    return codec.name
