"""What the app's own widgets take from the settings (the controller's name) reaches the screen
as visible symbols too, as controller text does (issue 10, item 1). 127.0.0.1 only."""

from __future__ import annotations

from tui_helpers import monitor


async def test_a_controller_name_with_control_characters_is_shown_as_symbols(tmp_path):
    async with monitor(tmp_path, name="cell\x1b]0;PWN\x07\u202e") as mon:
        await mon.until(lambda: "cell\u241b]0;PWN" in mon.bar() and "\\u202e" in mon.bar())  # Rich drops BEL
        screen = mon.app.export_screenshot()
        assert "\x1b" not in screen and "\x07" not in screen and "\u202e" not in screen


async def test_a_toast_quoting_text_with_control_characters_shows_symbols(tmp_path):
    async with monitor(tmp_path) as mon:
        mon.app.notify("S003 reads \x1b]2;PWN\x07\u202e", title="T\x1bc", markup=False)
        await mon.until(lambda: any("PWN" in n for n in mon.notes()))
        note = next(n for n in mon.notes() if "PWN" in n)
        assert note == "S003 reads \u241b]2;PWN\u2407\\u202e"  # what the toast is given to draw


async def test_the_editor_title_shows_a_hostile_variable_name_as_symbols(tmp_path):
    from hses_tui.sim import SimConfig
    from hses_tui.sim.hostile import VAR_NAME
    from hses_tui.tui.screens.editor import VariableEditor

    config = SimConfig(motion=False, hostile_text=True, encoding="utf-8")
    async with monitor(tmp_path, config=config, encoding="utf-8", allow_writes=True) as mon:
        await mon.jump("variables", "B010")
        await mon.until(lambda: "PWNVAR" in mon.text(), message="VARNAME.DAT's name for B010 never shown")
        panel = mon.app.panel("variables")
        await mon.until(lambda: panel.selected() is not None and str(panel.selected()) == "B010")
        await mon.press("e")
        await mon.until(lambda: isinstance(mon.app.screen, VariableEditor))
        await mon.until(lambda: "Edit B010" in mon.text())
        screen = mon.app.export_screenshot()
        assert "\x1b" not in screen and "&#27;" not in screen and "\u202e" not in screen
        assert "\u241b]2;PWNVAR" in mon.text() and VAR_NAME not in mon.text()
