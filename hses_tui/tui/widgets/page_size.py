"""How many rows a paged screen (Variables, I/O) reads: as many as its table shows (issue 11 §6).

Steps of 8 from 16 up: at 100x30 a page is 16 as before, 120x40 shows 32 and 200x50 40, and page
starts stay round numbers (B000, B032 ...). A page never holds fewer than 16 (a short terminal
scrolls the table instead) nor more than MOST (one read a round must stay small).
"""

from __future__ import annotations

from typing import Any

LEAST, STEP, MOST = 16, 8, 64


def page_rows(table: Any) -> int:
    """The page for ``table``'s height (its header row taken off); LEAST before it is laid out."""
    rows = (table.size.height or 0) - 1
    return max(LEAST, min(MOST, rows - rows % STEP))
