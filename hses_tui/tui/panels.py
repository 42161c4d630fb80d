"""The numbered screens of one controller, in the order of their keys (1 Dashboard .. 7 Log)."""

from __future__ import annotations

from .screens.alarms import Alarms
from .screens.base import Panel
from .screens.dashboard import Dashboard
from .screens.files import Files
from .screens.io import IOScreen
from .screens.log import EventLog
from .screens.system import System
from .screens.variables import Variables

PANELS: tuple[type[Panel], ...] = (Dashboard, Alarms, IOScreen, Variables, Files, System, EventLog)
