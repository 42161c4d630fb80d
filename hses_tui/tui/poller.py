"""The poll loop moved to ``hses_tui.session.poller`` (no Textual: a session runs it)."""

from hses_tui.session.poller import INTERVALS, Poller, Read

__all__ = ["INTERVALS", "Poller", "Read"]
