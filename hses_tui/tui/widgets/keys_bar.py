"""The footer: the keys of the current screen on one line.

Textual's Footer rebuilds its key widgets whenever the active bindings change (every screen switch
here), and each rebuilt key stays alive through a data-binding watcher on the Footer that is only
pruned when ``Footer.compact`` changes, which it never does (Textual 8.2.8; found by the soak,
docs/RELIABILITY.md). One Static line has no such widgets, and repaints only when its text changes.
"""

from __future__ import annotations

from rich.text import Text
from textual import events
from textual.widgets import Static


class KeysBar(Static):
    """One line: ``key description`` for every shown binding, the palette key at the right."""

    DEFAULT_CSS = """
    KeysBar {
        dock: bottom;
        height: 1;
        background: $footer-background;
        color: $footer-description-foreground;
    }
    """

    def __init__(self, **kwargs) -> None:
        super().__init__("", **kwargs)
        self._spans: list[tuple[int, int, str]] = []  # (start, end, key) for mouse clicks
        self._shown: str | None = None

    def on_mount(self) -> None:
        self.screen.bindings_updated_signal.subscribe(self, self._bindings_changed)
        self._render_keys()

    def on_unmount(self) -> None:
        self.screen.bindings_updated_signal.unsubscribe(self)

    def _bindings_changed(self, _screen) -> None:
        self._render_keys()

    def on_resize(self, _event: events.Resize) -> None:
        self._shown = None
        self._render_keys()

    def _render_keys(self) -> None:
        app = self.app
        seen: set[str] = set()
        parts: list[tuple[str, str, str, bool]] = []  # key, shown key, description, enabled
        palette = None
        for key, (_node, binding, enabled, _tooltip) in self.screen.active_bindings.items():
            if key == app.COMMAND_PALETTE_BINDING and app.ENABLE_COMMAND_PALETTE:
                palette = (key, app.get_key_display(binding), "palette", enabled)
                continue
            if not binding.show or binding.action in seen:
                continue
            seen.add(binding.action)
            parts.append((key, app.get_key_display(binding), binding.description, enabled))
        line = Text(no_wrap=True, overflow="ellipsis")
        spans: list[tuple[int, int, str]] = []
        for key, shown, description, enabled in parts:
            start = len(line)
            line.append(shown, style="bold" if enabled else "dim")
            line.append(f" {description}  ", style="" if enabled else "dim")
            spans.append((start, len(line) - 2, key))
        right = f"{palette[1]} {palette[2]}" if palette is not None else ""
        if palette is not None and len(line) + len(right) < self.size.width:  # only when it fits
            key, shown, description, _ = palette
            pad = self.size.width - len(line) - len(right)
            line.append(" " * pad)
            spans.append((len(line), len(line) + len(right), key))
            line.append(shown, style="bold")
            line.append(f" {description}")
        plain = line.plain
        if plain != self._shown:
            self._shown = plain
            self._spans = spans
            self.update(line)

    async def on_click(self, event: events.Click) -> None:
        for start, end, key in self._spans:
            if start <= event.x < end:
                event.stop()
                self.app.simulate_key(key)
                return
