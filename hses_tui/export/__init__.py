"""The Prometheus exporter (``hses-tui export``): controllers polled without an app, their latest
data served on ``/metrics`` by prometheus_client.

Modules: ``snapshot`` (what is known of one controller, immutable), ``poll`` (a session per
controller, hses_tui.session, with the exporter's reads, refreshing the snapshot), ``watch`` (the config's watch list), ``collector`` (snapshots -> metric families,
the stale-data rule), ``exporter`` (pollers + HTTP server). No textual, no rich
(tests/test_import_hygiene.py); prometheus_client is its one dependency beyond the client.
"""

from .exporter import DEFAULT_LISTEN, Exporter, Target
from .poll import ExportedController
from .snapshot import READINGS, AxisGroup, ControllerSnapshot, Watched
from .watch import WatchItem, parse_watch

__all__ = ["DEFAULT_LISTEN", "Exporter", "Target", "ExportedController", "READINGS", "AxisGroup",
           "ControllerSnapshot", "Watched", "WatchItem", "parse_watch"]
