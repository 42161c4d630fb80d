"""Exit codes of ``hses-tui`` and the usage error (docs/CLI.md)."""

EXIT_OK, EXIT_REFUSED, EXIT_USAGE, EXIT_UNREACHABLE = 0, 1, 2, 3
EXIT_INTERNAL = 70  # EX_SOFTWARE: a bug, not the operator's or the controller's doing
PROG = "hses-tui"


class UsageError(Exception):
    """A command-line mistake found after parsing (exit 2)."""


class Interrupted(KeyboardInterrupt):
    """Ctrl-c / SIGTERM after the command itself said what became of its work (e.g. OUTCOME
    UNKNOWN for a request that was sent): main adds no "nothing partial" line of its own."""
