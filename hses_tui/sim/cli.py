"""``hses-tui sim``: run the simulator standalone until SIGINT / SIGTERM."""

from __future__ import annotations

import argparse
import asyncio
import signal
import sys

from .config import SimConfig
from .models import MODELS
from .server import Faults, serve
from .simulator import Simulator


def _probability(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"{text} is not a probability between 0 and 1")
    return value


def _non_negative(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if value < 0:
        raise argparse.ArgumentTypeError("must be 0 or more")
    return value


def _port(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a port number") from None
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError("a port is 0-65535 (0 picks a free one)")
    return value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``hses-tui sim``."""
    parser.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1)")
    parser.add_argument("--port", type=_port, default=10040, help="robot-control port (0 = any free port)")
    parser.add_argument("--file-port", type=_port, default=10041, help="file-control port (0 = any free port)")
    parser.add_argument("--model", choices=sorted(MODELS), default="yrc1000", help="controller model")
    parser.add_argument("--seed", type=int, default=0, help="seed of the initial state and the fault RNG")
    parser.add_argument("--demo", action="store_true",
                        help="a lively cell: PLAY, remote, servo on, a job running (default: TEACH, servo off)")
    parser.add_argument("--no-motion", dest="motion", action="store_false", default=True,
                        help="freeze time: nothing moves by itself")
    parser.add_argument("--base-axes", type=int, default=0, choices=range(4), help="base axes (B1)")
    parser.add_argument("--station-axes", type=int, default=0, choices=range(7), help="station axes (S1)")
    parser.add_argument("--loss", type=_probability, default=0.0, help="probability of losing each datagram")
    parser.add_argument("--duplicate", type=_probability, default=0.0, help="probability of a duplicated answer")
    parser.add_argument("--reorder", type=_probability, default=0.0, help="probability of a reordered answer")
    parser.add_argument("--corrupt", type=_probability, default=0.0, help="probability of a corrupted answer")
    parser.add_argument("--latency-ms", type=_non_negative, default=0.0, help="delay of every answer")
    parser.add_argument("--jitter-ms", type=_non_negative, default=0.0, help="random extra delay")
    parser.add_argument("--service-ms", type=_non_negative, default=0.0,
                        help="per-request service time (real controllers take about 10-20 ms)")
    parser.add_argument("--service-serial", action="store_true",
                        help="serve requests strictly one after the other (a burst pays every service time)")
    parser.add_argument("--hostile", action="store_true",
                        help="seed hostile file names and invalid Shift-JIS text (reliability tests)")
    parser.add_argument("--hostile-text", nargs="?", const="utf-8", metavar="ENCODING",
                        help="put terminal control sequences (ESC, OSC, C0, C1, bidi) into every text field, "
                             "in ENCODING (default utf-8, which carries them all: open the app with --encoding utf-8)")
    parser.add_argument("--endless-transfers", action="store_true",
                        help="file saves and lists never send their last block (issue 9 fault)")
    parser.add_argument("--strict-repeats", action="store_true",
                        help="refuse a load's data block repeated late with E4A1 (default: ignore it)")
    parser.add_argument("--short-answers", action="store_true",
                        help="send 44-byte positions and 24-byte torques (no axes 7/8), as some controllers do")
    parser.add_argument("--files-in-play", action="store_true",
                        help="allow loading and deleting files in PLAY (a YRC1000 refuses them by default)")


def config_from(args: argparse.Namespace) -> tuple[SimConfig, Faults]:
    config = SimConfig(model=args.model, seed=args.seed, demo=args.demo, motion=args.motion,
                       base_axes=args.base_axes, station_axes=args.station_axes,
                       hostile_names=args.hostile, invalid_text=args.hostile,
                       hostile_text=args.hostile_text is not None, encoding=args.hostile_text or "cp932",
                       endless_download=args.endless_transfers, endless_list=args.endless_transfers,
                       repeated_block="strict" if args.strict_repeats else "ignore",
                       position_answer_size=44 if args.short_answers else 52,
                       torque_answer_size=24 if args.short_answers else 32,
                       load_needs_teach=False if args.files_in_play else None)
    faults = Faults(loss=args.loss, duplicate=args.duplicate, reorder=args.reorder, corrupt=args.corrupt,
                    delay_ms=args.latency_ms, jitter_ms=args.jitter_ms, service_ms=args.service_ms,
                    service_serial=args.service_serial,
                    seed=args.seed)
    return config, faults


async def _main(args: argparse.Namespace) -> int:
    config, faults = config_from(args)
    try:
        running = await serve(Simulator(config), args.host, args.port, args.file_port, faults)
    except OSError as exc:
        print(f"hses-tui sim: cannot listen on {args.host} ports {args.port}/{args.file_port}: {exc.strerror}. "
              "Choose other ports (--port 0 --file-port 0 picks free ones).", file=sys.stderr, flush=True)
        return 1
    stop = asyncio.Event()
    loop = asyncio.get_running_loop()
    for sig in (signal.SIGINT, signal.SIGTERM):
        try:
            loop.add_signal_handler(sig, stop.set)
        except (NotImplementedError, RuntimeError):  # not on this platform
            pass
    host, port = running.robot_address
    _, fport = running.file_address
    print(f"listening robot={host}:{port} file={host}:{fport}", flush=True)
    try:
        await stop.wait()
    finally:
        await running.close()
    return 0


def run(args: argparse.Namespace) -> int:
    """Run until SIGINT / SIGTERM; 0 on a clean stop, 1 when the ports cannot be bound."""
    try:
        return asyncio.run(_main(args))
    except KeyboardInterrupt:
        return 0
