"""``python -m hses_tui``: the same program as the ``hses-tui`` command."""

from hses_tui.cli import main

raise SystemExit(main())
