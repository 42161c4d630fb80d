"""The Prometheus collector: turns each controller's latest snapshot into metric families.

It runs on prometheus_client's HTTP thread at scrape time and reads only snapshots (immutable,
replaced whole by the polling side): a scrape never waits on a controller or on the event loop.

Stale data (docs/EXPORTER.md): while a controller does not answer, ``hses_up`` is 0 and none of
its value series are exported, only what stays true (link state, counters, data age). While it
answers, a reading whose last attempt failed, or older than the session's limit (three poll
rounds, at least 2 s: hses_tui.session.stale_after), is left out too; its
``hses_data_age_seconds{reading=...}`` says how old the last good one is.
"""

from __future__ import annotations

import time
from typing import Callable, Iterable, Iterator

from prometheus_client.core import (
    CounterMetricFamily,
    GaugeMetricFamily,
    InfoMetricFamily,
    Metric,
)
from prometheus_client.registry import Collector

from hses_tui.protocol.text import Text

from .snapshot import READINGS, ControllerSnapshot

LINK_STATES = ("ONLINE", "TIMING OUT", "OFFLINE")
# Counters of the client (LinkStats) exported as they are: local counts, true even when offline.
STATS = (("sent", "requests_sent", "Requests sent to the controller (both ports), retries included"),
         ("answered", "answers", "Answers received that matched a request"),
         ("timeouts", "timeouts", "Requests that got no answer in time"),
         ("retries", "retries", "Reads sent again after a timeout (writes are never resent)"),
         ("discarded", "discarded_datagrams", "Datagrams thrown away: late, duplicate, foreign "
          "or malformed"))


def _text(value: object) -> str:
    """Controller text (a protocol Text, or a name from its name files) as a label value: its
    visible form (PROTOCOL.md §4.1), so no control character reaches whoever prints the label."""
    if not isinstance(value, Text):
        value = Text(str(value).encode("utf-8", "surrogatepass"), "utf-8")
    return value.shown


class HsesCollector(Collector):
    """Metric families for every snapshot that ``snapshots()`` returns (one per controller)."""

    def __init__(self, snapshots: Callable[[], Iterable[ControllerSnapshot]],
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.snapshots = snapshots
        self.clock = clock

    def describe(self) -> list[Metric]:
        return []  # families depend on the data; registering must not call collect() early

    def collect(self) -> Iterator[Metric]:
        now = self.clock()
        snaps = list(self.snapshots())
        C = ("controller",)
        up = GaugeMetricFamily("hses_up", "1 while the controller answers and its data is fresh, "
                               "else 0 (then no value series are exported for it)", labels=C)
        age = GaugeMetricFamily("hses_data_age_seconds", "Seconds since the last good read of each "
                                "kind of data (absent: never read)", labels=C + ("reading",))
        link = GaugeMetricFamily("hses_link_state", "Connection state as the status bar shows it "
                                 "(1 for the current state)", labels=C + ("state",))
        changes = CounterMetricFamily("hses_link_changes", "Changes of the connection state "
                                      "(ONLINE / TIMING OUT / OFFLINE)", labels=C)
        rounds = CounterMetricFamily("hses_poll_rounds", "Poll rounds started", labels=C)
        stats = {key: CounterMetricFamily(f"hses_{name}", text, labels=C)
                 for key, name, text in STATS}
        info = InfoMetricFamily("hses_controller", "Controller identity (from model detection)",
                                labels=C + ("address", "model", "software_version"))
        names = GaugeMetricFamily("hses_names", "Names known from the controller's name files "
                                  "(IONAME.DAT, EXIONAME.DAT, VARNAME.DAT) and where they came "
                                  "from", labels=C + ("source",))
        rtt = GaugeMetricFamily("hses_rtt_seconds", "Round trip of the latest answered request "
                                "(a single attempt)", labels=C)
        bits = GaugeMetricFamily("hses_status", "Status bits (0x72): running, servo_on, alarm, "
                                 "teach, play, command_remote, hold_*, ...", labels=C + ("bit",))
        # job_name, not job: Prometheus gives every scraped series its own `job` label.
        job = InfoMetricFamily("hses_job", "The executing job (task 0, master)",
                               labels=C + ("job_name",))
        line = GaugeMetricFamily("hses_job_line", "Line of the executing job", labels=C)
        step = GaugeMetricFamily("hses_job_step", "Step of the executing job", labels=C)
        speed = GaugeMetricFamily("hses_speed_override_ratio", "Speed override (1 = 100 %)",
                                  labels=C)
        cycle = GaugeMetricFamily("hses_cycle_start_timestamp_seconds", "Unix time at which the "
                                  "exporter saw the latest cycle start (RUNNING rising, or the "
                                  "job's line going back while running)", labels=C)
        n_alarms = GaugeMetricFamily("hses_alarms_active", "Active alarms (0-4)", labels=C)
        alarm = InfoMetricFamily("hses_alarm", "The newest active alarm (absent when none)",
                                 labels=C + ("code", "subcode", "name"))
        position = GaugeMetricFamily("hses_axis_position_pulses", "Current position of each axis "
                                     "(0x75, pulses)", labels=C + ("group", "axis"))
        torque = GaugeMetricFamily("hses_axis_torque_ratio", "Torque of each axis (0x77; "
                                   "1 = rated torque)", labels=C + ("group", "axis"))
        variable = GaugeMetricFamily("hses_variable", "Watched variables and registers (config "
                                     "'watch')", labels=C + ("address", "name"))
        io = GaugeMetricFamily("hses_io", "Watched I/O bytes (config 'watch'; bit 0 = lowest "
                               "signal)", labels=C + ("address",))
        signal = GaugeMetricFamily("hses_io_signal", "Each signal of a watched I/O byte (0/1), "
                                   "with its name from IONAME.DAT", labels=C + ("signal", "name"))
        for s in snaps:
            c, stale_after = s.name, s.stale_after
            fresh = {name: not s.reading(name).stale(now, stale_after) for name in READINGS}
            up.add_metric([c], 1.0 if fresh["status"] else 0.0)
            for name in READINGS:
                reading_age = s.reading(name).age(now)
                if reading_age is not None:
                    age.add_metric([c, name], reading_age)
            for state in LINK_STATES:
                link.add_metric([c, state], 1.0 if s.link == state else 0.0)
            changes.add_metric([c], s.link_changes)
            rounds.add_metric([c], s.rounds)
            for key, family in stats.items():
                family.add_metric([c], float(s.stats.get(key) or 0))
            names.add_metric([c, s.names_source], s.names)
            if s.model:
                info.add_metric([c, s.address, _text(s.model), _text(s.software)], {})
            if not fresh["status"]:
                continue  # not answering: nothing old is shown as current (module docstring)
            if s.stats.get("rtt_last_ms") is not None:
                rtt.add_metric([c], float(s.stats["rtt_last_ms"]) / 1000.0)
            status = s.reading("status").value
            for bit, on in status.bits().items():
                bits.add_metric([c, bit], 1.0 if on else 0.0)
            if fresh["job"]:
                j = s.reading("job").value
                job.add_metric([c, _text(j.name)], {})
                line.add_metric([c], j.line)
                step.add_metric([c], j.step)
                speed.add_metric([c], j.speed_override_raw / 10000.0)
            if s.cycle_started is not None:
                cycle.add_metric([c], s.cycle_started)
            if not (status.alarm or status.error):
                n_alarms.add_metric([c], 0)  # the status bits say so: nothing to read
            elif fresh["alarms"]:
                alarms = s.reading("alarms").value
                n_alarms.add_metric([c], len(alarms))
                if alarms:
                    a = alarms[0]
                    alarm.add_metric([c, str(a.code), str(a.data), _text(a.name)], {})
            for name, family, scale in (("positions", position, 1.0), ("torque", torque, 0.01)):
                if fresh[name]:
                    for g in s.reading(name).value:
                        for axis, value in zip(g.axes, g.values):
                            family.add_metric([c, g.group, axis], value * scale)
            if fresh["watch"]:
                for w in s.reading("watch").value:
                    if w.kind == "io":
                        io.add_metric([c, w.address], w.value)
                    else:
                        family = signal if w.kind == "signal" else variable
                        family.add_metric([c, w.address, _text(w.name)], w.value)
        yield from (up, age, link, changes, rounds, *stats.values(), info, names, rtt, bits, job, line,
                    step, speed, cycle, n_alarms, alarm, position, torque, variable, io, signal)
