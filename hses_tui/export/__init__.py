"""The Prometheus exporter (``hses-tui export``): controllers polled without an app, their latest
data served on ``/metrics`` by prometheus_client (docs/EXPORTER.md).

Modules: ``snapshot`` (what is known of one controller, immutable), ``poll`` (a session per
controller, hses_tui.session, with the exporter's reads and the controller's names, refreshing
the snapshot), ``watch`` (the config's watch list), ``collector`` (snapshots -> metric families,
the stale-data rule), ``exporter`` (clients, poll tasks, HTTP server). No textual, no rich
(tests/test_import_hygiene.py).
"""

from .exporter import DEFAULT_LISTEN, Exporter, Target
from .poll import ExportedController
from .snapshot import READINGS, AxisGroup, ControllerSnapshot, Watched
from .watch import WatchItem, parse_watch

__all__ = ["DEFAULT_LISTEN", "Exporter", "Target", "ExportedController", "READINGS", "AxisGroup",
           "ControllerSnapshot", "Watched", "WatchItem", "parse_watch"]
