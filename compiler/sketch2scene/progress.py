"""Terminal progress for long builds: one line per stage with its time, a spinner
while it runs (rich), nothing with --quiet. The library only calls `stage(name)`."""
from __future__ import annotations

import sys
import time


class StageProgress:
    """Callable as on_stage(name): ends the running stage, starts the next."""

    def __init__(self, quiet: bool = False, stream=None):
        self.quiet = quiet
        self.stream = stream or sys.stderr
        self._name: str | None = None
        self._t0 = 0.0
        self._status = None
        self._console = None
        if not quiet:
            from rich.console import Console

            self._console = Console(file=self.stream, highlight=False)

    def __call__(self, name: str) -> None:
        self._finish()
        self._name, self._t0 = name, time.perf_counter()
        if self._console is not None and self._console.is_terminal:
            self._status = self._console.status(f"{name} ...")
            self._status.start()

    def _finish(self) -> None:
        if self._status is not None:
            self._status.stop()
            self._status = None
        if self._name is not None and self._console is not None:
            self._console.print(f"  [green]done[/green] {self._name:<10} {time.perf_counter() - self._t0:7.2f} s")
        self._name = None

    def close(self) -> None:
        self._finish()

    def __enter__(self) -> "StageProgress":
        return self

    def __exit__(self, *exc) -> None:
        if exc[0] is not None and self._status is not None:
            self._status.stop()
            self._status = None
            self._name = None
        self._finish()
