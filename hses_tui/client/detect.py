"""What controller is this? Model, software, S-variable width, axes, optional commands.

Nothing is assumed from a model name (users.md P6: sources disagree on DX200): the S width is
probed with 0x8C (PROTOCOL.md §5.24: a DX100 answers it as an unknown command), axis names come
from 0x74, and the YRC1000-only commands (0x0411-0x0413, §5.25-5.27) are tried once.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from hses_tui import protocol as P
from hses_tui.protocol import ControllerError, VarType

from .errors import Unreachable

if TYPE_CHECKING:
    from .client import HSESClient

__all__ = ["ControllerInfo", "detect", "probe_s_width", "FAMILY_BY_VERSION"]

# Software-version prefixes per controller generation (PROTOCOL.md §4.1 / §0.1). A guess for
# display only; behaviour always follows what was probed.
FAMILY_BY_VERSION = (("YAS", "YRC1000"), ("YBS", "YRC1000micro"), ("DN", "DX200"),
                     ("DS", "DX100"), ("FS", "FS100"))

OPTIONAL_PROBES = ("alarm_detail", "encoder_temperature", "regen_power", "converter_temperature")


@dataclass(frozen=True)
class ControllerInfo:
    """What ``HSESClient.detect()`` learned about one controller.

    ``axes`` maps each control group present ("R1", "B1", "S1", ...) to its axis names from
    0x74 (absent axes left out); ``optional`` holds the names of the optional commands that
    answered (see OPTIONAL_PROBES).
    """

    model: str
    software_version: str
    parameter_version: str = ""
    s_width: int = 16
    axes: dict[str, tuple[str, ...]] = field(default_factory=dict)
    optional: frozenset[str] = frozenset()

    @property
    def family(self) -> str:
        """Controller generation guessed from the software version ("YRC1000", "DX100", "?")."""
        for prefix, family in FAMILY_BY_VERSION:
            if self.software_version.startswith(prefix):
                return family
        return "?"

    @property
    def groups(self) -> tuple[str, ...]:
        return tuple(self.axes)

    def supports(self, feature: str) -> bool:
        return feature in self.optional

    def as_dict(self) -> dict:
        return {"model": self.model, "software_version": self.software_version,
                "parameter_version": self.parameter_version, "family": self.family,
                "s_width": self.s_width, "axes": {g: list(a) for g, a in self.axes.items()},
                "optional": sorted(self.optional)}


def _absent(error: ControllerError) -> bool:
    """An answer that means "no such command / instance here" rather than a real failure."""
    return error.status in (0x08, 0x28) or error.code in (0xA000, 0xA001)


async def probe_s_width(client: "HSESClient") -> int:
    """32 if the controller answers 0x8C (32-byte S variables), else 16."""
    try:
        await client.execute(P.read_variable(VarType.S, 0, s_width=32,
                                             encoding=client.config.encoding))
    except ControllerError:
        return 16  # 0x08 / A000 on DX100; any other refusal: stay with the safe width
    return 32


async def _probe_groups(client: "HSESClient") -> dict[str, tuple[str, ...]]:
    axes: dict[str, tuple[str, ...]] = {}
    for kind, last in (("R", 8), ("B", 8), ("S", 24)):
        for n in range(1, last + 1):
            group = f"{kind}{n}"
            try:
                config = await client.read_axis_config(group)
            except ControllerError as error:
                if _absent(error):
                    break
                raise
            names = tuple(config.present) if hasattr(config, "present") else tuple(
                name for name in config.names if name)
            if not names:
                break
            axes[group] = names
    return axes


async def _probe_optional(client: "HSESClient", robot: str) -> frozenset[str]:
    probes = {
        "alarm_detail": lambda: P.read_alarm_detail(1, encoding=client.config.encoding),
        "encoder_temperature": lambda: P.read_encoder_temperature(robot),
        "regen_power": lambda: P.read_regen_power(),
        "converter_temperature": lambda: P.read_converter_temperature(1),
    }
    found = set()
    for name, build in probes.items():
        try:
            await client.execute(build())
        except ControllerError:
            continue
        except Unreachable:
            continue  # a controller that drops unknown commands: treat as absent
        found.add(name)
    return frozenset(found)


async def detect(client: "HSESClient") -> ControllerInfo:
    """Probe the controller behind ``client`` (all reads; nothing is changed)."""
    system = await client.read_system_info(11)
    s_width = await probe_s_width(client)
    axes = await _probe_groups(client)
    robot = next((g for g in axes if g.startswith("R")), "R1")
    optional = await _probe_optional(client, robot)
    return ControllerInfo(
        model=str(system.model).strip(),
        software_version=str(system.software_version).strip(),
        parameter_version=str(system.parameter_version).strip(),
        s_width=s_width,
        axes=axes,
        optional=optional,
    )
