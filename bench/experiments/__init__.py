"""Reproducible experiments behind bench/RESULTS.md "Proposed fixes" (not part of ``python -m bench``)."""
