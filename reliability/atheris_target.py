"""Coverage-guided fuzzing with atheris (libFuzzer) of the same targets as fuzzing.py.

    .venv/bin/python -m reliability.atheris_target -runs=1000000 -max_len=600

Only if ``pip install atheris`` worked into the venv (never a project dependency). A failure
raises, which libFuzzer reports with the crashing input saved as crash-<sha1>.
"""

from __future__ import annotations

import random
import sys

import atheris

with atheris.instrument_imports(include=["hses_tui"]):
    from hses_tui.protocol import Division
    from hses_tui.sim import SimConfig, Simulator

    from reliability.fuzzing import Report, _Fallback, check_answers, check_codec

import logging

_report = Report("atheris")
_rng = random.Random(0)
_fallback = _Fallback()
logging.getLogger("hses_tui.sim").addHandler(_fallback)
logging.getLogger("hses_tui.sim").propagate = False
_sims = [Simulator(SimConfig(motion=False)), Simulator(SimConfig(motion=False, model="dx100", error_style="cip"))]
_count = 0


def test_one_input(data: bytes) -> None:
    global _count
    _count += 1
    if _count % 50_000 == 0:  # fresh state now and then, as the random fuzzer does
        _sims[0] = Simulator(SimConfig(motion=False))
    check_codec(data, _report, _rng)
    for sim in _sims:
        before = len(_fallback.records)
        division = Division.FILE if data[9:10] == b"\x02" else Division.ROBOT
        handler = sim.handle_file if division == Division.FILE else sim.handle_robot
        answers = handler(data, ("127.0.0.1", 40000))
        if len(_fallback.records) > before:
            _report.fail(data, "simulator fallback: " + _fallback.records[-1][-300:])
        check_answers(data, answers, division, _report)
    if _report.failures:
        raise AssertionError(_report.examples[-1])


def main() -> None:
    atheris.Setup(sys.argv, test_one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
