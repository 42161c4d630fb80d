"""Typed messages from the session (its poll loop) to the screens.

Frequent updates implement ``can_replace`` so that a UI which falls behind shows only the latest
snapshot instead of working through a queue of old ones (coalescing, as Toolong does).
"""

from __future__ import annotations

from typing import Any

from textual.message import Message


class StatusUpdated(Message):
    """A fresh status (0x72) read: the essentials every screen and the status bar show."""

    def __init__(self, status: Any, rtt_ms: float) -> None:
        super().__init__()
        self.status = status
        self.rtt_ms = rtt_ms

    def can_replace(self, message: Message) -> bool:
        return isinstance(message, StatusUpdated)


class AlarmsUpdated(Message):
    """The active alarms (0x70, slots 1-4), read while the ALARM or ERROR bit is set."""

    def __init__(self, alarms: list[Any]) -> None:
        super().__init__()
        self.alarms = alarms

    def can_replace(self, message: Message) -> bool:
        return isinstance(message, AlarmsUpdated)


class ScreenData(Message):
    """What the visible screen asked the session to read, for that screen only; ``key`` is the
    part (a screen may read several, each with its own age; default: the screen's only one)."""

    def __init__(self, screen_id: str, data: Any, key: str = "") -> None:
        super().__init__()
        self.screen_id = screen_id
        self.data = data
        self.key = key or screen_id

    def can_replace(self, message: Message) -> bool:
        # Textual asks the older message whether the newer one supersedes it. None is a screen's
        # "nothing new this round" (the alarm history read once, the System screen between its
        # reads): it never supersedes a result still waiting to be shown.
        return (isinstance(message, ScreenData) and message.screen_id == self.screen_id
                and message.key == self.key and (message.data is not None or self.data is None))


class LinkChanged(Message):
    """The connection state changed (ONLINE / TIMING OUT / OFFLINE)."""

    def __init__(self, state: str, detail: str = "") -> None:
        super().__init__()
        self.state = state
        self.detail = detail


class ControllerDetected(Message):
    """Model detection finished (model, software version, S width, axis names)."""

    def __init__(self, info: Any) -> None:
        super().__init__()
        self.info = info


class PollProblem(Message):
    """A poll failed for a reason other than silence: shown in words, the loop goes on."""

    def __init__(self, text: str) -> None:
        super().__init__()
        self.text = text

    def can_replace(self, message: Message) -> bool:
        return isinstance(message, PollProblem)


class PanelFailed(Message):
    """A panel's read failed (its old values stay, shown as stale with ``reason``)."""

    def __init__(self, screen_id: str, reason: str) -> None:
        super().__init__()
        self.screen_id = screen_id
        self.reason = reason

    def can_replace(self, message: Message) -> bool:
        return isinstance(message, PanelFailed) and message.screen_id == self.screen_id
