"""``hses-tui``: open the monitor, run the simulator, or script a controller from the shell.

Exit status: 0 success, 1 the controller refused (its reason in words), 2 usage error (including
"not permitted" and invalid values: nothing was sent), 3 timeout or unreachable (a write or
control command says "outcome unknown"). Never a traceback for an expected error.

Start-up cost matters for scripts: textual is imported only when the app opens, rich only when a
human-readable table or progress bar is printed (docs/CLI.md).
"""

from .exits import (
           EXIT_INTERNAL,
           EXIT_OK,
           EXIT_REFUSED,
           EXIT_UNREACHABLE,
           EXIT_USAGE,
           PROG,
           UsageError,
)
from .main import main
from .parser import build_parser

__all__ = ["main", "build_parser", "EXIT_OK", "EXIT_REFUSED", "EXIT_USAGE", "EXIT_UNREACHABLE", "EXIT_INTERNAL",
           "PROG", "UsageError"]
