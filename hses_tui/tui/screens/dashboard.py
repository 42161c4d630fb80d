"""Screen 1, Dashboard: every status bit by name, the executing job, positions, torque, position error."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.widgets import Static

from hses_tui.client import NoAnswer
from hses_tui.protocol import ControllerError

from ..widgets.job_listing import JobListingView
from ..widgets.lines import Column, LineTable
from ..widgets.tables import set_text
from .base import Panel
from .overview import Overview

#: Status bits in the pendant's words, in PROTOCOL.md §5.3 order.
STATUS_BITS = (
    ("step", "STEP"), ("one_cycle", "1 CYCLE"), ("auto_continuous", "AUTO"), ("running", "RUNNING"),
    ("speed_limited", "SPEED LIMIT"), ("teach", "TEACH"), ("play", "PLAY"), ("command_remote", "REMOTE"),
    ("hold_pendant", "HOLD PENDANT"), ("hold_external", "HOLD EXTERN"), ("hold_command", "HOLD COMMAND"),
    ("alarm", "ALARM"), ("error", "ERROR"), ("servo_on", "SERVO ON"),
)
#: The job box's lines: name, line and step, speed override.
JOB_LINES = ("job-name", "job-step", "job-speed")
DEFAULT_PULSE_AXES = ("S", "L", "U", "R", "B", "T", "E", "W")
DEFAULT_CART_AXES = ("X", "Y", "Z", "Rx", "Ry", "Rz", "Re", "")
#: The axes lines: the group's pulse and cartesian positions side by side, then torque and position error.
#: Each as wide as its widest value (int32 pulses, torque and position error; cartesian µm or
#: 0.0001° as mm / degrees), so that none is ever cut; 75 cells in all, for an 80-column terminal.
#: Axis names are 4 bytes (§5.5); a control character in one shows as a longer symbol, hence 6.
AXES_COLUMNS = (
    Column("Axis", 6), Column("Pulse", 11, right=True), Column("", 6), Column("Cartesian", 12, right=True),
    Column("Unit", 4), Column("Torque %", 11, right=True), Column("Pos err", 11, right=True),
)


@dataclass
class DashboardData:
    """One round of dashboard reads; None where the controller refused or lacks the data."""

    job: Any = None
    pulse: Any = None
    cartesian: Any = None
    torque: Any = None
    position_error: Any = None
    pulse_names: tuple[str, ...] | None = None
    cart_names: tuple[str, ...] | None = None
    missing: tuple[str, ...] = ()
    group: str = "R1"


async def _maybe(what: str, missing: list[str], call) -> Any:
    try:
        return await call
    except NoAnswer:
        raise
    except ControllerError:
        missing.append(what)
        return None


class Dashboard(Overview, Panel):
    """Status bits, job, the positions of one control group (R1 first; ``g`` steps through the groups the
    controller has), pulse and cartesian side by side, torque and position error."""

    SCREEN_ID = "dashboard"
    TITLE = "Dashboard"
    BINDINGS = [
        ("h", "app.control('hold')", "Hold"),
        ("o", "app.control('servo')", "Servo"),
        Binding("y", "app.control('cycle')", "Cycle", show=False),
        Binding("j", "app.control('select')", "Select job", show=False),
        Binding("s", "app.control('start')", "Start job", show=False),
        ("g", "next_group", "Group"),
        *Overview.OVERVIEW_BINDINGS,
    ]

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.group = "R1"
        self._names: tuple[tuple[str, ...], tuple[str, ...]] | None = None
        self._status: Any = None

    def compose(self) -> ComposeResult:
        yield from self.compose_banner()  # alarms first, at every size (issue 11 §1)
        with Horizontal(id="dash-top"):
            yield Static(id="bits")
            with Vertical(id="job"):  # a line each: LINE and STEP change without repainting the rest
                for line in JOB_LINES:
                    yield Static(id=line, classes="job-line")
        yield Static(id="hold-note")
        with Horizontal(id="dash-body"):  # side by side from 120 columns (overview.py)
            with Vertical(id="dash-left"):
                yield LineTable(AXES_COLUMNS, max_rows=len(DEFAULT_PULSE_AXES), id="axes")
                yield Static(id="posture")
                yield from self.compose_switch()  # below 118 columns: which panel is under the positions
                yield from self.compose_trends()
            with Vertical(id="dash-right"):
                yield from self.compose_watch()
                yield JobListingView(classes="executing", id="job-listing")  # the rows left: the job in context

    def on_mount(self) -> None:
        set_text(self.query_one("#bits", Static), self._bits_text(None))
        self._show_job(Text("JOB   -"))
        set_text(self.query_one("#posture", Static), Text(""))
        self.overview_mount()

    def action_next_group(self) -> None:
        """Show the next control group the controller reported (R1 -> B1 -> S1 -> R1)."""
        info = getattr(self.app, "info", None)
        groups = tuple(info.groups) if info is not None and info.groups else ("R1",)
        following = groups[(groups.index(self.group) + 1) % len(groups)] if self.group in groups else groups[0]
        if following != self.group:
            self.group, self._names = following, None
            # The torque trends are one group's axes: another group's are other values (overview.py).
            self.trends.drop(self.trends.keys("torque "))
            self.app.poll_now()
        self.app.notify(f"Dashboard shows {self.group}" + ("" if len(groups) > 1 else " (the only group)"),
                        timeout=2)

    #: Each part has its own age (issue 10 item 2): the status bits, the job, the positions and
    #: the torque / position error are read apart, and dim apart when stale.
    PARTS = {"status": "#bits", "job": "#job, #job-listing", "positions": "#axes", "torque": "#axes"}

    def reads(self) -> dict[str, Any]:
        return {"job": self.read_job, "positions": self.read_positions, "torque": self.read_torque,
                "watch": self.read_watch}

    async def read_job(self, client: Any) -> DashboardData:
        missing: list[str] = []
        job = await _maybe("job", missing, client.read_job())
        return DashboardData(job=job, missing=tuple(missing), group=self.group)

    async def read_positions(self, client: Any) -> DashboardData:
        missing: list[str] = []
        group = self.group
        robot = group.startswith("R")  # only robots have a cartesian current position (§5.6)
        data = DashboardData(group=group)
        if self._names is None:
            config = await _maybe("axis configuration", missing, client.read_axis_config(group, False))
            cart = await _maybe("axis configuration", missing, client.read_axis_config(group, True)) if robot else None
            data.pulse_names = tuple(config.names) if config else DEFAULT_PULSE_AXES
            data.cart_names = tuple(cart.names) if cart else (DEFAULT_CART_AXES if robot else ("",) * 8)
        data.pulse = await _maybe("pulse position", missing, client.read_position(group, False))
        if robot:
            data.cartesian = await _maybe("cartesian position", missing, client.read_position(group, True))
        data.missing = tuple(dict.fromkeys(missing))
        return data

    async def read_torque(self, client: Any) -> DashboardData:
        missing: list[str] = []
        group = self.group
        torque = await _maybe("torque", missing, client.read_torque(group))
        position_error = await _maybe("position error", missing, client.read_position_error(group))
        return DashboardData(torque=torque, position_error=position_error, missing=tuple(missing), group=group)

    async def read(self, client: Any) -> DashboardData:
        """Every part in one go (for a caller that wants them together)."""
        self._parts = {key: await read(client) for key, read in self.reads().items()}
        return self._combined()

    _parts: dict[str, DashboardData] = {}

    def show_read(self, key: str, data: DashboardData) -> None:
        if self.overview_read(key, data):
            return  # the watch list's (overview.py)
        if data.group != self.group:
            return  # read before the operator switched groups
        self._parts = {**self._parts, key: data}
        self.show(self._combined())

    def _combined(self) -> DashboardData:
        parts = {k: d for k, d in self._parts.items() if d.group == self.group}
        job, axes, torque = parts.get("job"), parts.get("positions"), parts.get("torque")
        missing = [m for d in (job, axes, torque) if d is not None for m in d.missing]
        return DashboardData(
            job=job.job if job else None, pulse=axes.pulse if axes else None,
            cartesian=axes.cartesian if axes else None, torque=torque.torque if torque else None,
            position_error=torque.position_error if torque else None,
            pulse_names=axes.pulse_names if axes else None, cart_names=axes.cart_names if axes else None,
            missing=tuple(dict.fromkeys(missing)), group=self.group)

    def on_status(self, status: Any) -> None:
        if status != self._status:
            self._status = status
            set_text(self.query_one("#bits", Static), self._bits_text(status), layout=False)  # 58x4 (app.tcss)
        self._hold_note(status)
        self.overview_status(status)

    #: How each hold is released, in the pendant's words (issue 10 item 5).
    RELEASE = {"pendant": "release it with the HOLD key on the pendant",
               "external": "release the external hold input"}

    def _hold_note(self, status: Any) -> None:
        """HOLD ON in words, and how to release it; nothing while no hold is on."""
        note = self.query_one("#hold-note", Static)
        sources = status.hold_sources if status is not None else ()
        lines = []
        for source in sources:
            how = self.RELEASE.get(source)
            if how is None:  # command hold: ours to release, after a confirmation
                armed = self.hses.session.actions.armed("control")
                how = ("press h to release it (asks first)" if armed
                       else "arm control (ctrl+p) and press h to release it (asks first)")
            lines.append(f"HOLD ON ({source}): the robot is held; {how}.")
        text = "\n".join(lines)
        if str(note.content) != text:
            set_text(note, Text(text, style="bold"))
        note.display = bool(lines)

    def _show_job(self, job: Text) -> None:
        lines = list(job.split("\n", allow_blank=True))
        for index, line_id in enumerate(JOB_LINES):
            widget = self.query_one(f"#{line_id}", Static)
            text = lines[index] if index < len(lines) else Text("")
            # LINE / STEP and SPEED are one short line each: no layout pass for a new number (T2).
            set_text(widget, text, layout=line_id == "job-name")

    def _bits_text(self, status: Any) -> Text:
        out = Text()
        theme = self.app.current_theme
        on_style = f"bold {theme.accent or 'cyan'}"
        for i, (attr, label) in enumerate(STATUS_BITS):
            on = bool(status is not None and getattr(status, attr))
            # A filled / hollow square says on / off without relying on colour.
            out.append(("■ " if on else "□ ") + f"{label:<13}", style=on_style if on else "dim")
            if i % 4 == 3:
                out.append("\n")
        return out

    def show(self, data: DashboardData) -> None:
        if data.group != self.group:
            return  # read before the operator switched groups
        if data.pulse_names is not None:
            self._names = (data.pulse_names, data.cart_names or DEFAULT_CART_AXES)
        pulse_names, cart_names = self._names or (DEFAULT_PULSE_AXES, DEFAULT_CART_AXES)
        job = Text()
        if data.job is not None:
            job.append("JOB   ")
            job.append(str(data.job.name) or "-", style="bold")  # literal: job names are controller text
            job.append(f"\nLINE  {data.job.line}   STEP {data.job.step}")
            job.append(f"\nSPEED {data.job.speed_override_percent:.2f} %")
        else:
            job.append("JOB   not available")
        self._show_job(job)

        rows = []
        present = len([n for n in pulse_names if n])
        count = max(present, 6) if self.group.startswith("R") else max(present, 1)
        for axis in range(count):
            # axis(): None for an axis a short answer did not carry (§4.2, §5.8): "-", not 0.
            pulse = data.pulse.axis(axis) if data.pulse is not None else None
            cart_values = data.cartesian.values() if data.cartesian is not None else None
            cart = (cart_values[axis] if cart_values is not None and data.cartesian.axis(axis) is not None
                    else None)
            unit = data.cartesian.unit(axis) if data.cartesian is not None else ""
            torque = data.torque.axis(axis) if data.torque is not None else None
            perr = data.position_error.axis(axis) if data.position_error is not None else None
            decimals = 3 if unit == "mm" else 4
            rows.append((
                pulse_names[axis] if axis < len(pulse_names) else "",
                "-" if pulse is None else f"{pulse:d}",
                cart_names[axis] if axis < len(cart_names) else "",
                "-" if cart is None else f"{cart:.{decimals}f}",
                unit,
                "-" if torque is None else f"{torque:d}",
                "-" if perr is None else f"{perr:d}",
            ))
        self.query_one("#axes", LineTable).show_rows(rows)

        posture = Text()
        posture.append(f"Group {self.group}", style="bold")  # g steps through the groups
        posture.append("   ")
        if data.cartesian is not None:
            c = data.cartesian
            posture.append(f"Figure {int(c.figure)}: {c.figure.describe()}   Tool {c.tool}   User {c.user_frame}"
                           f"   Frame {c.frame.name}")
        if data.missing:
            posture.append(("\n" if posture else "") + "Not available: " + ", ".join(data.missing), style="dim")
        set_text(self.query_one("#posture", Static), posture)
