"""``python -m bench.experiments.app_bytes``: the app's terminal bytes and CPU in short windows, same
harness as benchmark 5 (100x32 pty, 10 Hz, axes moving), ``--seconds`` each (default 5).

Proposal T1 (axes as one Static per line) was measured here against the app of the time; it is now
the app itself (widgets/lines.py), so only the app as is is left to run. Add a variant (an entry
module that patches the app at start-up) to measure the next proposal beside it."""

from __future__ import annotations

import argparse

from ..common import SimProcess
from ..ptyapp import PtyApp

VARIANTS = {"as is": ("-m", "hses_tui")}


def main() -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.experiments.app_bytes")
    parser.add_argument("--seconds", type=float, default=5.0)
    args = parser.parse_args()
    with SimProcess(demo=True, config={"motion": True}) as sim:
        robot, file = sim.addresses[0]
        for name, entry in VARIANTS.items():
            with PtyApp(["--host", "127.0.0.1", "--port", str(robot), "--file-port", str(file), "--interval", "0.1"],
                        entry=entry) as app:
                if not app.pump(30.0, until=b"SERVO ON"):
                    raise RuntimeError(f"{name}: no data on screen")
                app.pump(1.0)
                cpu0, bytes0 = app.cpu_seconds(), app.bytes
                app.pump(args.seconds)
                print(f"{name:28s} {(app.bytes - bytes0) / args.seconds / 1000:6.1f} KB/s  "
                      f"{(app.cpu_seconds() - cpu0) / args.seconds * 100:5.1f} % of a core")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
