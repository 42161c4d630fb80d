"""Screen 6, System: system information, hour meters, axis configuration, temperatures."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from rich.text import Text
from textual.app import ComposeResult
from textual.containers import Horizontal
from textual.widgets import DataTable, Label

from hses_tui.client import NoAnswer
from hses_tui.protocol import ControllerError

from ..widgets.tables import InfoTable, set_text, sync_rows
from .base import Panel

#: Hour meters (0x88 instances, PROTOCOL.md §5.20) in the maintenance staff's words.
METERS = ((1, "control power on"), (10, "servo power (total)"), (110, "playback (total)"),
          (210, "moving (total)"), (301, "operation (application 1)"))
INFO = ((11, "R1"), (101, "application 1"))
#: The slow-changing data is re-read at most this often.
REFRESH_S = 5.0


@dataclass
class SystemData:
    """What the System screen shows; None or a reason where the controller has no such data."""

    info: list[tuple[str, Any]] = field(default_factory=list)
    meters: list[tuple[str, Any]] = field(default_factory=list)
    axes: Any = None
    cart_axes: Any = None
    encoder_temp: Any = None
    converter_temp: Any = None
    missing: list[str] = field(default_factory=list)


class System(Panel):
    """Read every few seconds while visible (hour meters change slowly)."""

    SCREEN_ID = "system"
    TITLE = "System"
    EVERY = {"system": REFRESH_S}

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._due = 0.0

    def compose(self) -> ComposeResult:
        with Horizontal(id="sys-top"):
            info = InfoTable(id="sys-info")
            info.add_column("Group", key="group", width=13)
            info.add_column("Software", key="software", width=24)
            info.add_column("Model", key="model", width=16)
            info.add_column("Param", key="param", width=8)
            yield info
        meters = InfoTable(id="meters")
        meters.add_column("Hour meter", key="what", width=25)
        meters.add_column("Since", key="start", width=16)
        meters.add_column("Elapsed", key="elapsed", width=13)
        yield meters
        axes = InfoTable(id="sys-axes")
        axes.add_column("R1 axis", key="what", width=12)
        for i in range(8):
            axes.add_column(str(i + 1), key=f"a{i}", width=5)
        yield axes
        yield Label("", id="sys-missing")

    def activated(self) -> None:
        self._due = 0.0

    async def read(self, client: Any) -> SystemData | None:
        now = self.hses.clock.monotonic()
        if now < self._due:
            return None
        self._due = now + REFRESH_S
        data = SystemData()

        async def get(what: str, call) -> Any:
            try:
                return await call
            except NoAnswer:
                raise
            except ControllerError:
                data.missing.append(what)
                return None

        for instance, label in INFO:
            data.info.append((label, await get(f"system info {label}", client.read_system_info(instance))))
        for instance, label in METERS:
            data.meters.append((label, await get(f"hour meter {label}", client.read_management_time(instance))))
        data.axes = await get("axis configuration", client.read_axis_config("R1", False))
        data.cart_axes = await get("axis configuration", client.read_axis_config("R1", True))
        data.encoder_temp = await get("encoder temperature", client.read_encoder_temperature("R1"))
        data.converter_temp = await get("converter temperature", client.read_converter_temperature(1))
        return data

    def show(self, data: SystemData | None) -> None:
        if data is None:
            return
        rows = []
        for label, info in data.info:
            if info is None:
                rows.append((label, (label, "not available", "", "")))
            else:
                rows.append((label, (label, Text(str(info.software_version)), Text(str(info.model)),
                                     Text(str(info.parameter_version)))))
        sync_rows(self.query_one("#sys-info", DataTable), rows)
        rows = []
        for label, meter in data.meters:
            if meter is None:
                rows.append((label, (label, "not available", "")))
            else:
                rows.append((label, (label, Text(str(meter.start)), Text(str(meter.elapsed)))))
        sync_rows(self.query_one("#meters", DataTable), rows)

        def axis_row(name: str, values: Any) -> tuple[str, tuple[Any, ...]]:
            cells = [Text(str(v)) for v in values] if values is not None else [Text("-")] * 8
            return name, (name, *cells)

        temps = list(data.encoder_temp.values) if data.encoder_temp else None
        if temps is not None and data.axes:
            # 0x0411 answers 8 values whatever the robot has (§5.25): an absent axis (an empty
            # name in 0x74) has no encoder, so its 0 is not shown as 0 °C.
            temps = [t if name else "" for t, name in zip(temps, data.axes.names)] + temps[len(data.axes.names):]
        rows = [
            axis_row("pulse axes", data.axes.names if data.axes else None),
            axis_row("cartesian", data.cart_axes.names if data.cart_axes else None),
            axis_row("encoder °C", temps),
        ]
        sync_rows(self.query_one("#sys-axes", DataTable), rows)
        notes = []
        if data.converter_temp is not None:
            celsius = getattr(data.converter_temp, "celsius", data.converter_temp)
            notes.append(f"Converter temperature (servo board 1): {celsius} °C")
        if data.missing:
            notes.append("Not available on this controller: " + ", ".join(dict.fromkeys(data.missing)))
        set_text(self.query_one("#sys-missing", Label), Text("\n".join(notes)))
