"""One poll round read for a recording or for ``watch``: what the controller answered, as JSON.

The same reads the app's poll loop makes for the status bar and the Dashboard (status; the active
alarms while the ALARM/ERROR bit is set; the job; pulse, cartesian and torque of one group), plus
the watched variables. A read the controller refuses is ``None`` from then on (it lacks the data,
and asking every round would only cost time); a round without an answer is lost as a whole:
every field ``None``, never the previous values (team rule: a lost answer is a gap).
"""

from __future__ import annotations

import time
from typing import Any, Sequence

from hses_tui import protocol as P
from hses_tui.client import NoAnswer

from . import codec

Target = tuple[P.VarType, int, int]  # variable type, first index, count


def parse_targets(texts: Sequence[str]) -> list[Target]:
    """``B000 IO1001 D010-D012`` -> targets; InvalidRequest (with the accepted forms) otherwise."""
    out: list[Target] = []
    for text in texts:
        if "-" in text:
            out.append(P.parse_range(text))
        else:
            address = P.parse_address(text)
            out.append((address.var, address.index, 1))
    return out


def labels(targets: Sequence[Target]) -> list[str]:
    return [str(P.Address(var, start + i)) for var, start, count in targets for i in range(count)]


async def read_values(client: Any, targets: Sequence[Target]) -> dict[str, Any]:
    """The watched variables by address; NoAnswer and ControllerError propagate."""
    if any(var is P.VarType.S for var, _, _ in targets):
        await client.probe_s_width()
    values: dict[str, Any] = {}
    for var, start, count in targets:
        got = ([await client.read_variable(var, start)] if count == 1
               else await client.read_range(var, start, count))
        for i, value in enumerate(got):
            values[str(P.Address(var, start + i))] = codec.value_out(value)
    return values


class RoundReader:
    """Reads rounds from an open client: ``await reader.read()`` -> one round's fields."""

    def __init__(self, client: Any, targets: Sequence[Target] = (), group: str = "R1") -> None:
        self.client = client
        self.targets = list(targets)
        self.group = group
        self.refused: set[str] = set()  # reads this controller does not have
        self._had_alarms = False

    async def read(self) -> dict[str, Any]:
        client = self.client
        fields: dict[str, Any] = {}
        try:
            started = time.monotonic()
            status = await client.read_status()
            fields["rtt_ms"] = round((time.monotonic() - started) * 1000.0, 2)
            fields["status"] = codec.status_out(status)
            if status.alarm or status.error or self._had_alarms:
                alarms = await self._maybe("alarms", client.read_active_alarms)
                self._had_alarms = bool(status.alarm or status.error or alarms)
                fields["alarms"] = codec.alarms_out(alarms)
            else:  # the controller says there is none (§5.3): nothing to ask
                fields["alarms"] = []
            fields.update(await self.read_rest())
        except NoAnswer as exc:
            fields = {name: None for name in codec.FIELDS}
            fields["lost"] = str(exc)
        fields["link"] = str(getattr(client, "link", ""))
        return fields

    async def read_rest(self) -> dict[str, Any]:
        """What follows the status in a round: job, positions, torque, watched values."""
        client, group = self.client, self.group
        fields: dict[str, Any] = {"job": codec.job_out(await self._maybe("job", client.read_job))}
        fields["pulse"] = codec.position_out(await self._maybe("pulse", client.read_position, group, False))
        fields["cartesian"] = codec.position_out(
            await self._maybe("cartesian", client.read_position, group, True)
            if group.startswith("R") else None)
        fields["torque"] = codec.axes_out(await self._maybe("torque", client.read_torque, group))
        if self.targets:
            try:
                fields["values"] = await read_values(client, self.targets)
            except P.ControllerError:  # checked before the recording began: a passing refusal
                fields["values"] = None
        return fields

    async def _maybe(self, what: str, call: Any, *args: Any) -> Any:
        if what in self.refused:
            return None
        try:
            return await call(*args)
        except P.ControllerError:
            self.refused.add(what)
            return None


__all__ = ["RoundReader", "Target", "labels", "parse_targets", "read_values"]
