"""The scripting subcommands, each on an open client (one coroutine per command)."""

from __future__ import annotations

import contextlib
import os
import sys
from typing import TYPE_CHECKING, Any, Callable, Iterator, Sequence

from hses_tui import protocol as P
from hses_tui.client import LocalFileError, TransferError, Unreachable
from hses_tui.client._aio import asyncio  # imported when first used (issue 14)

from .exits import EXIT_OK, EXIT_REFUSED, EXIT_UNREACHABLE, Interrupted, UsageError
from .output import Output, error, format_value, progress_reporter

if TYPE_CHECKING:
    from hses_tui.client import HSESClient
    from hses_tui.config import Settings


def _label(var: P.VarType, index: int) -> str:
    return str(P.Address(var, index))


async def cmd_status(client: HSESClient, args, out: Output) -> int:
    status = await client.read_status()
    cycle = status.cycle.label if status.cycle else "?"
    summary = {"mode": status.mode.value, "cycle": cycle, "command_remote": status.command_remote,
               "running": status.running, "servo_on": status.servo_on, "hold": status.hold,
               "hold_sources": list(status.hold_sources), "alarm": status.alarm,
               "error": status.error, "bits": status.bits(), "data1": status.data1,
               "data2": status.data2}
    if out.as_json:
        out.json(summary)
    else:
        out.table(f"Status of {client.address}", ["bit", "state"],
                  [(name, "ON" if on else "off") for name, on in status.bits().items()])
        holds = ", ".join(status.hold_sources) or "none"
        out.line(f"{status.mode.value}  {cycle}  {'RUNNING' if status.running else 'stopped'}  "
                 f"servo {'ON' if status.servo_on else 'OFF'}  hold: {holds}"
                 f"{'  ALARM' if status.alarm else ''}{'  ERROR' if status.error else ''}")
    return EXIT_OK


def _alarm_row(alarm: P.Alarm) -> list[str]:
    return [str(alarm.code), str(alarm.data), str(alarm.type), alarm.time.text, alarm.name.text]


async def cmd_alarms(client: HSESClient, args, out: Output) -> int:
    if not args.history:
        alarms = await client.read_active_alarms()
        if out.as_json:
            out.json({"active": alarms})
        elif alarms:
            out.table("Active alarms", ["code", "sub code", "type", "time", "name"],
                      [_alarm_row(a) for a in alarms])
        else:
            out.line("No active alarms.")
        return EXIT_OK
    if args.count < 1 or args.count > 100:
        raise UsageError("--count is 1-100")
    names = ["major", "minor", "user_system", "user", "offline"]
    chosen = names if args.category == "all" else [args.category]
    history: dict[str, list] = {}
    for name in chosen:
        category = P.AlarmCategory[name.upper()]
        history[name] = await client.read_alarm_history(category, args.count)
    if out.as_json:
        out.json({"history": history})
        return EXIT_OK
    for name, alarms in history.items():
        if alarms:
            out.table(f"Alarm history: {name}", ["#", "code", "sub code", "type", "time", "name"],
                      [[str(i)] + _alarm_row(a) for i, a in enumerate(alarms, 1)])
        else:
            out.line(f"Alarm history: {name}: empty")
    return EXIT_OK


async def cmd_job(client: HSESClient, args, out: Output) -> int:
    job = await client.read_job(args.task)
    if out.as_json:
        out.json({"task": args.task, "name": job.name, "line": job.line, "step": job.step,
                  "speed_override_percent": job.speed_override_percent})
    else:
        out.table(f"Executing job (task {args.task})", ["item", "value"],
                  [("job", job.name.text), ("line", str(job.line)), ("step", str(job.step)),
                   ("speed override", f"{job.speed_override_percent:.2f} %")])
    return EXIT_OK


async def cmd_position(client: HSESClient, args, out: Output) -> int:
    group = args.group.upper()
    pulse = await client.read_position(group)
    names = (await client.read_axis_config(group)).names
    cartesian = None
    if group.startswith("R"):
        cartesian = await client.read_position(group, cartesian=True)
    if out.as_json:
        out.json({"group": group, "axis_names": list(names), "pulse": pulse,
                  "cartesian": cartesian})
        return EXIT_OK
    rows = []
    cart_names = ("X", "Y", "Z", "Rx", "Ry", "Rz", "Re", "-")
    pulses = pulse.values()
    cart = cartesian.values() if cartesian else ()
    for i in range(8):
        name = names[i] if i < len(names) else ""
        if not name and (i >= len(cart) or not cart[i]) and not pulses[i]:
            continue
        c = f"{cart_names[i]} {cart[i]:.3f} {cartesian.unit(i)}" if cartesian and i < 6 else ""
        if cartesian and i < 6 and cartesian.axis(i) is None:
            c = f"{cart_names[i]} not sent"  # a short answer (§4.2): unknown, not 0
        p = "not sent" if pulse.axis(i) is None else str(int(pulses[i]))
        rows.append((name or str(i + 1), p, c))
    out.table(f"Position of {group}", ["axis", "pulse", "cartesian (base)"], rows)
    if cartesian:
        out.line(f"figure {int(cartesian.figure)} ({cartesian.figure.describe()}), tool "
                 f"{cartesian.tool}, user frame {cartesian.user_frame}")
    return EXIT_OK


async def cmd_system(client: HSESClient, args, out: Output) -> int:
    info = await client.detect()
    hours: dict[str, Any] = {}
    for instance, label in ((1, "control power on"), (10, "servo power on"), (110, "playback"),
                            (210, "motion")):
        try:
            t = await client.read_management_time(instance)
        except P.ControllerError:
            continue
        hours[label] = {"since": t.start.text, "elapsed": t.elapsed.text}
    temperatures: dict[str, Any] = {}
    robot = next((g for g in info.axes if g.startswith("R")), None)
    if robot and info.supports("encoder_temperature"):
        values = (await client.read_encoder_temperature(robot)).values
        temperatures["encoder"] = list(values[:len(info.axes[robot])])
    if info.supports("converter_temperature"):
        temperatures["converter"] = [(await client.read_converter_temperature(1)).celsius]
    if out.as_json:
        out.json({"controller": info.as_dict(), "management_time": hours,
                  "temperatures": temperatures})
        return EXIT_OK
    rows = [("model", info.model), ("software", info.software_version),
            ("parameters", info.parameter_version), ("family (guess)", info.family),
            ("S variables", f"{info.s_width} bytes"),
            ("optional commands", ", ".join(sorted(info.optional)) or "none")]
    rows += [(f"axes {g}", " ".join(a)) for g, a in info.axes.items()]
    rows += [(f"{k}", f"{v['elapsed']} since {v['since']}") for k, v in hours.items()]
    rows += [(f"{k} temperature", " ".join(f"{t} °C" for t in v))
             for k, v in temperatures.items()]
    out.table(f"System {client.address}", ["item", "value"], rows)
    return EXIT_OK


def _parse_assignments(texts: Sequence[str], client: HSESClient) -> list[tuple[P.VarType, int, Any]]:
    parsed = []
    for text in texts:
        if "=" not in text:
            raise UsageError(f"{text!r}: write ADDRESS=VALUE, e.g. B005=3")
        name, _, raw = text.partition("=")
        address = P.parse_address(name.strip())
        if address.var.positional:
            raise UsageError(f"{address}: position variables are edited in the app, axis by axis")
        value = address.var.parse_value(raw, client.config.encoding, client.s_width)
        parsed.append((address.var, address.index, value))
    return parsed


async def cmd_write(client: HSESClient, args, out: Output) -> int:
    if any(P.parse_address(a.partition("=")[0].strip()).var is P.VarType.S
           for a in args.assignments if "=" in a):
        await client.probe_s_width()  # a read: the S width decides what fits
    # Every value validated, and every request built, before anything is written.
    parsed = _parse_assignments(args.assignments, client)
    s_width, encoding = client.s_width, client.config.encoding
    ops = [P.write_variable(var, index, value, s_width=s_width, encoding=encoding)
           for var, index, value in parsed]
    try:
        old = [await client.read_variable(var, index) for var, index, _ in parsed]
    except (Unreachable, P.ProtocolError, P.ControllerError):
        # The reason follows (main); first what became of the write: "read B005: no answer"
        # alone left open whether B005 was written.
        error("write: nothing was written (each value is read before it is written, and that read failed):")
        raise
    report: list[dict[str, Any]] = []
    status = EXIT_OK
    for (var, index, value), op, before in zip(parsed, ops, old):
        address = _label(var, index)
        try:
            await client.execute(op)
        except (KeyboardInterrupt, asyncio.CancelledError):  # ctrl-c, SIGTERM, terminal closed
            error(f"{address}: interrupted while waiting for its answer: OUTCOME UNKNOWN, it may or may "
                  "not have been written; check it before writing again")
            _stopped_at(address, report, parsed)
            raise Interrupted from None  # said: main adds no "nothing partial was left behind"
        except BaseException:
            _stopped_at(address, report, parsed)
            raise
        try:
            after = await client.read_variable(var, index)
        except (Unreachable, P.ProtocolError, P.ControllerError) as exc:
            # The write was answered: it is done, but what the controller now holds is unknown.
            # Say so, stop (the link may be going), and never call it verified or not.
            report.append({"address": address, "old": before, "new": None, "verified": None,
                           "written": True, "read_back": f"failed: {exc}"})
            error(f"{address}: written (the controller answered), read-back failed: check before "
                  f"writing again ({exc})")
            _stopped_at(address, report, parsed, written=True)
            status = EXIT_UNREACHABLE
            break
        verified = after == var.normalize(value, s_width, encoding)
        report.append({"address": address, "old": before, "new": after, "verified": verified})
        if not verified:
            status = EXIT_REFUSED
    if out.as_json:
        out.json(report)
    else:
        out.table(f"Written to {client.address}", ["address", "old", "new", "verified"],
                  [(r["address"], format_value(r["old"]),
                    "?" if r["verified"] is None else format_value(r["new"]),
                    "yes" if r["verified"] else "NO: read-back differs" if r["verified"] is False
                    else "written; read-back failed: check before writing again")
                   for r in report])
    return status


def _stopped_at(address: str, report: list[dict[str, Any]], parsed: list, written: bool = False) -> None:
    """Say exactly what became of every assignment when a write command stops at ``address``
    (``written``: its write was answered, its read-back failed; otherwise its write failed)."""
    before = report[:-1] if written else report
    left = [_label(var, index) for var, index, _ in parsed][len(before) + 1:]
    parts = []
    if any(r["verified"] for r in before):
        parts.append("before it, written and read back: " + ", ".join(r["address"] for r in before if r["verified"]))
    if any(r["verified"] is False for r in before):
        parts.append("written but read back different: "
                     + ", ".join(r["address"] for r in before if r["verified"] is False))
    parts.append(f"not sent: {', '.join(left) or 'none'}")
    error(f"stopped at {address}; " + "; ".join(parts))


@contextlib.contextmanager
def _says_what_became() -> Iterator[None]:
    """On ctrl-c / SIGTERM during a transfer, say what became of it (blocks.py puts that into the
    KeyboardInterrupt, or the asyncio client's CancelledError) before the interrupt ends the
    command."""
    try:
        yield
    except BaseException as stop:
        what = stop.args[0] if stop.args else None
        if not isinstance(what, TransferError) or isinstance(stop, Exception):
            raise
        error(f"{'OUTCOME UNKNOWN: ' if what.outcome_unknown else ''}{what}")
        if isinstance(stop, KeyboardInterrupt):
            raise Interrupted from None  # said: main adds no "nothing partial was left behind"
        raise


async def cmd_files(client: HSESClient, args, out: Output, settings: Settings) -> int:
    action = args.files_command
    if action == "ls":
        listing = await client.list_files(args.pattern)
        for name in listing.refused:
            error(f"warning: refused a file name from the controller: {name}")
        if out.as_json:
            out.json({"files": list(listing), "refused": list(listing.refused)})
        else:
            for name in listing:
                out.line(name)
        return EXIT_OK
    from pathlib import Path  # here: the files commands only (start-up, issue 14)

    if action == "get":
        import hashlib
        dest = Path(args.dest) if args.dest else settings.download_dir
        if args.dest and args.dest.endswith(("/", os.sep)) and not dest.is_dir():
            raise LocalFileError(f"the folder {args.dest} does not exist; nothing was downloaded")
        if not args.dest and not dest.is_dir():  # the settings' download_dir is a folder, never the file
            raise LocalFileError(f"the download folder {dest} does not exist (download_dir in the "
                                 "settings): create it or give a destination; nothing was downloaded")
        with progress_reporter(f"get {args.name}", True) as progress, _says_what_became():
            path = await client.download(args.name, dest, progress, overwrite=args.overwrite)
        data = path.read_bytes()
        result = {"name": args.name, "path": str(path), "size": len(data),
                  "sha256": hashlib.sha256(data).hexdigest()}
        out.json(result) if out.as_json else out.line(f"{args.name} -> {path} ({len(data)} bytes)")
        return EXIT_OK
    if action == "put":
        source = Path(args.file)
        from .main import asks
        if not asks(args):  # else the confirmation said it
            note = named_inside(args, settings.encoding)
            if note:
                sys.stderr.write(f"hses-tui: note: upload {source}{note}\n")
        with progress_reporter(f"put {source.name}", True) as progress, _says_what_became():
            name = await client.upload(source, args.name, progress)
        out.json({"name": name, "source": str(source)}) if out.as_json else out.line(
            f"{source} -> {name} on {client.config.host}")
        return EXIT_OK
    await client.delete(args.name)
    out.json({"deleted": args.name}) if out.as_json else out.line(f"deleted {args.name}")
    return EXIT_OK


def named_inside(args, encoding: str = "cp932") -> str:
    """`` (its //NAME line says TEST: ...)`` when the job inside is named otherwise than the file
    it is loaded as: the controller may store it under that name (context.inner_name)."""
    from pathlib import Path

    from hses_tui.context import inner_name
    from hses_tui.protocol import shown

    source = Path(args.file)
    try:
        with source.open("rb") as local:
            job = inner_name(args.name or source.name, local.read(4096), encoding)
    except OSError:
        return ""  # the upload says why it cannot read it
    if job is None:
        return ""
    return f" (its //NAME line says {shown(job)}: the controller may store it as job {shown(job)})"


async def cmd_control(client: HSESClient, args, out: Output) -> int:
    sent = client.stats.sent
    try:
        await _control(client, args)
    except (KeyboardInterrupt, asyncio.CancelledError):  # ctrl-c, SIGTERM, terminal closed
        # A control command is never resent (PROTOCOL.md §10): once it left, only the
        # controller knows whether it was applied.
        if client.stats.sent == sent:
            raise  # interrupted before anything was sent: main's "nothing partial" is true
        said = getattr(args, "state", None) or getattr(args, "cycle", None)  # hold on, cycle auto
        what = f"control {args.action}" + (f" {said}" if said else "")
        error(f"OUTCOME UNKNOWN: {what} was sent; check the controller before sending it again")
        raise Interrupted from None
    out.json({"done": args.action}) if out.as_json else out.line(f"{args.action}: done")
    return EXIT_OK


async def _control(client: HSESClient, args) -> None:
    action = args.action
    if action == "reset":
        await client.alarm_reset()
    elif action == "cancel":
        await client.error_cancel()
    elif action == "hold":
        await client.set_hold(args.state == "on")
    elif action == "servo":
        await client.set_servo(args.state == "on")
    elif action == "cycle":
        await client.set_cycle(args.cycle)
    elif action == "select":
        await client.select_job(args.job, args.line)
    elif action == "start":
        await client.start_job()
    else:
        await client.show_message(args.text)


async def cmd_backup(client: HSESClient, args, out: Output) -> int:
    from .backup import cmd_backup as backup  # the transfers' module, for this command only

    return await backup(client, args, out)


COMMANDS: dict[str, Callable] = {
    "status": cmd_status, "alarms": cmd_alarms, "job": cmd_job, "position": cmd_position,
    "system": cmd_system, "write": cmd_write, "backup": cmd_backup,
    "control": cmd_control,
}
