"""Reliability and safety under hostile conditions: the fault matrix, fuzzing and the soak (a tool
of its own, apart from the benchmarks in bench/).

Everything runs on 127.0.0.1 only, against the real simulator through the real client and the
real app (Textual pilot). ``scripts/fault_matrix.py``, ``scripts/fuzz.py`` and ``scripts/soak.py``
are the full forms; ``tests/test_fault_*.py`` and ``tests/test_fuzz_*.py`` run short forms in CI.
"""
