"""Benchmarks of hses-tui (issue 4): ``python -m bench`` runs them all and prints a table.

Every figure is reported beside a baseline measured in the same run. The simulator always binds
127.0.0.1 and runs in a separate process wherever client CPU is measured, so its CPU is not counted.
"""
