"""The app is a shell the screens do not know (docs/ARCHITECTURE.md, tui): nothing in tui/screens/,
tui/widgets/ or the shell's own pieces imports an app module (app.py, fleet.py, replay.py), not
even under TYPE_CHECKING or inside a function; they type against tui/shell.py. Read with ast
from the source, so an import that is never executed is seen too."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import hses_tui.tui

TUI = Path(hses_tui.tui.__file__).parent
#: The modules that build an App out of the rest: importing one from below is a cycle.
APPS = {"hses_tui.tui.app", "hses_tui.tui.fleet", "hses_tui.tui.replay"}
#: The shell's pieces, mixed into HsesApp or used by it, typed against shell.py.
PIECES = ("shell.py", "operator.py", "file_flows.py", "updates.py", "navigation.py", "palette.py", "panels.py",
          "context.py")


def module_name(path: Path) -> str:
    parts = path.relative_to(TUI.parent.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported_modules(source: str, module: str, is_package: bool = False) -> set[str]:
    """Every module ``source`` (the text of ``module``) imports anywhere, by absolute name; a
    ``from X import y`` counts as X and as X.y (y may be a module)."""
    package = module if is_package else module.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                where = ".".join(base + ([node.module] if node.module else []))
            else:
                where = node.module or ""
            found.add(where)
            found.update(f"{where}.{alias.name}" for alias in node.names)
    return found


def below_the_apps() -> list[Path]:
    files = sorted((TUI / "screens").rglob("*.py")) + sorted((TUI / "widgets").rglob("*.py"))
    return files + [TUI / name for name in PIECES]


@pytest.mark.parametrize("path", below_the_apps(), ids=lambda p: str(p.relative_to(TUI)))
def test_no_screen_widget_or_piece_imports_an_app(path: Path) -> None:
    assert path.exists(), path
    imports = imported_modules(path.read_text(encoding="utf-8"), module_name(path), path.name == "__init__.py")
    assert not imports & APPS, f"{path.relative_to(TUI)} imports {sorted(imports & APPS)}: type against tui/shell.py"


@pytest.mark.parametrize("source", [
    "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from ..app import HsesApp\n",
    "def f():\n    from hses_tui.tui import app\n",
    "import hses_tui.tui.fleet as fleet\n",
])
def test_the_check_sees_a_hidden_app_import(source: str) -> None:
    # The check itself works: a TYPE_CHECKING import, a function's import, an absolute one.
    assert imported_modules(source, "hses_tui.tui.screens.some") & APPS


def test_the_pieces_are_the_ones_mixed_into_the_app() -> None:
    # A piece added to HsesApp's bases is a file this test reads (a new mixin is listed above).
    from hses_tui.tui.app import HsesApp

    ours = {Path(c.__module__.replace(".", "/")).name + ".py" for c in HsesApp.__mro__[1:]
            if c.__module__.startswith("hses_tui.tui.")}
    assert ours <= set(PIECES), ours - set(PIECES)
