"""Keys that arrive together (fast typing, one SSH packet) act in the order they were typed
(widgets/steady_input.py): Textual ran an Input's own bindings (backspace, the arrows) only after
the printable keys of the same read, so "backspace 4" on a value selected on focus left "", and
"backspace backspace 4 2" in the variable editor left "" instead of "42".

The keys are handed to the app's driver in one go, as a terminal read does (pilot.press waits for
the app between keys, which hides it)."""

from __future__ import annotations

import pytest
from textual import events
from textual.app import App, ComposeResult
from textual.widgets import Input

from hses_tui.sim import SimConfig
from hses_tui.tui.widgets.steady_input import SteadyInput
from test_tui_writes import open_editor
from tui_helpers import monitor


def burst(app: App, *keys: str) -> None:
    """``keys`` to the driver at once: nothing runs in the app between them."""
    for key in keys:
        event = events.Key(key, key if len(key) == 1 else None)
        event.set_sender(app)
        app._driver.send_message(event)


class OneField(App):
    def compose(self) -> ComposeResult:
        yield SteadyInput("71", id="field")


@pytest.mark.parametrize("keys, typed", [
    (("backspace", "4"), "4"),  # the selection (select on focus) deleted, then 4
    (("backspace", "backspace", "4", "2"), "42"),
    (("end", "backspace", "4"), "74"),
    (("left", "4"), "471"),
    (("home", "right", "9"), "791"),
])
async def test_editing_keys_that_arrive_together_act_in_turn(keys, typed):
    app = OneField()
    async with app.run_test() as pilot:
        field = app.query_one("#field", Input)
        await pilot.pause()
        assert field.has_focus and field.value == "71"
        burst(app, *keys)
        await pilot.pause()
        await pilot.wait_for_scheduled_animations()
        assert field.value == typed


async def test_the_variable_editor_gets_the_value_typed_quickly(tmp_path):
    def prepare(sim):
        sim.state.b[10] = 71

    async with monitor(tmp_path, SimConfig(motion=False), prepare=prepare, allow_writes=True) as mon:
        editor = await open_editor(mon, "B010")
        field = editor.query_one("#value", Input)
        await mon.until(lambda: field.has_focus and field.value == "71")
        burst(mon.app, "backspace", "backspace", "4", "2")
        await mon.until(lambda: field.value == "42", message=f"the field says {field.value!r}")
