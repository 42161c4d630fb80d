"""The layers stay apart (docs/ARCHITECTURE.md): checked in fresh interpreters via sys.modules."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

PROBE = """
import json, sys
{body}
print(json.dumps(sorted(m for m in sys.modules if m.split('.')[0] in ('textual', 'rich'))))
"""


def loaded_ui_modules(body: str) -> list[str]:
    result = subprocess.run([sys.executable, "-c", PROBE.format(body=body)], capture_output=True,
                            text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("package", ["hses_tui.protocol", "hses_tui.client", "hses_tui.sim",
                                     "hses_tui.config", "hses_tui.session", "hses_tui.session.poll_thread",
                                     "hses_tui.context",
                                     "hses_tui.export", "hses_tui.record", "hses_tui.cli.record",
                                     "hses_tui.jsonsafe", "hses_tui.fleet", "hses_tui.fleet.demo",
                                     "hses_tui.cli.fleet", "hses_tui.watch_config"])
def test_core_packages_load_neither_textual_nor_rich(package: str) -> None:
    assert loaded_ui_modules(f"import {package}") == []


@pytest.mark.parametrize("package", ["hses_tui.protocol", "hses_tui.client", "hses_tui.protocol.values"])
def test_every_lazily_exported_name_loads_neither_textual_nor_rich(package: str) -> None:
    # These packages load a module when one of its names is first used (PEP 562, issue 14):
    # importing the package alone would check nothing, so every name is looked up.
    body = f"import {package} as p\nfor name in p.__all__:\n    getattr(p, name)"
    assert loaded_ui_modules(body) == []


def test_probe_can_see_a_ui_import() -> None:
    # The probe itself works: importing rich is seen.
    assert "rich" in loaded_ui_modules("import rich.table")


def test_scripting_command_does_not_load_textual() -> None:
    # A real scripting subcommand run to its end (a usage refusal needs no controller).
    body = ("from hses_tui.cli import main\n"
            "code = main(['write', '--host', '127.0.0.1', 'B005=3'])\n"
            "assert code == 2, code")
    modules = loaded_ui_modules(body)
    assert not [m for m in modules if m.startswith("textual")]


def test_json_status_against_a_silent_port_loads_neither() -> None:
    # --json output needs no rich; the command runs through the client to a timeout (exit 3).
    body = ("import socket\n"
            "s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(('127.0.0.1', 0))\n"
            "port = s.getsockname()[1]\n"
            "from hses_tui.cli import main\n"
            "code = main(['status', '--host', '127.0.0.1', '--port', str(port), '--timeout',"
            " '0.05', '--retries', '0', '--json'])\n"
            "assert code == 3, code")
    assert loaded_ui_modules(body) == []
