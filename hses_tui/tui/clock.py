"""The clock moved to ``hses_tui.session.clock`` (the core needs it without Textual)."""

from hses_tui.session.clock import Clock, FixedClock

__all__ = ["Clock", "FixedClock"]
