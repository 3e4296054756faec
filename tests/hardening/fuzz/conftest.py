"""Counts of the fault suite by outcome, printed at the end of the run."""
from __future__ import annotations

from collections import Counter

OUTCOMES: Counter = Counter()


def pytest_terminal_summary(terminalreporter):
    if OUTCOMES:
        parts = ", ".join(f"{k} {v}" for k, v in sorted(OUTCOMES.items()))
        terminalreporter.write_line(f"fault suite outcomes: {parts} ({sum(OUTCOMES.values())} cases)")
