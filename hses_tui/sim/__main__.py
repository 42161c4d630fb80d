"""``python -m hses_tui.sim``: the standalone simulator (same as ``hses-tui sim``)."""

import argparse
import sys

from .cli import add_arguments, run


def main() -> int:
    parser = argparse.ArgumentParser(prog="python -m hses_tui.sim", description="Run a simulated HSES controller.")
    add_arguments(parser)
    return run(parser.parse_args())


if __name__ == "__main__":
    sys.exit(main())
