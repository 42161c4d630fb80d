"""An Input whose cursor does not blink: nothing repaints while the operator thinks (SSH links)."""

from __future__ import annotations

from textual.reactive import reactive
from textual.widgets import Input


class SteadyInput(Input):
    """Input with a steady cursor."""

    cursor_blink = reactive(False, init=False)
