"""An Input whose cursor does not blink (nothing repaints while the operator thinks, SSH links),
and whose editing keys act in the order they were typed.

Textual (8.2.8) runs an Input's own bindings (backspace, delete, the arrows, home, end...) only
once the key has bubbled up from the Input, after the keys that came with it in one read have
been typed already: "backspace 4" sent together (fast typing, or one SSH packet) into a value
selected on focus typed "4" over the selection and then deleted it (an empty field; "71", then
backspace, backspace, 4, 2 gave "", and a slower "2" left "2": a value the operator did not type,
shown in the write's confirmation). Here they run as the key arrives, in turn.
"""

from __future__ import annotations

from textual import events
from textual.reactive import reactive
from textual.widgets import Input


class SteadyInput(Input):
    """Input with a steady cursor; its editing keys act in turn (see the module's docstring)."""

    cursor_blink = reactive(False, init=False)

    async def _on_key(self, event: events.Key) -> None:
        if not event.is_printable:
            for binding in self._bindings.key_to_bindings.get(event.key, ()):
                if not binding.priority and await self.app.run_action(binding.action, self):
                    event.stop()
                    event.prevent_default()
                    self._restart_blink()
                    return
        await super()._on_key(event)
