"""Terminal progress for long builds: one line per stage with its time, a spinner
while it runs (rich), nothing with --quiet. The library only calls `stage(name)`."""
from __future__ import annotations

import sys
import threading
import time


class StageProgress:
    """Callable as on_stage(name): ends the running stage, starts the next.
    heartbeat_s: while a stage runs longer, say so every heartbeat_s seconds (a
    line when the stream is not a terminal, the spinner's text on a terminal)."""

    def __init__(self, quiet: bool = False, stream=None, heartbeat_s: float | None = None):
        self.quiet = quiet
        self.stream = stream or sys.stderr
        self._name: str | None = None
        self._t0 = 0.0
        self._status = None
        self._console = None
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._beat = None
        if not quiet:
            from rich.console import Console

            self._console = Console(file=self.stream, highlight=False)
            if heartbeat_s:
                self._beat = threading.Thread(target=self._heartbeat, args=(heartbeat_s,), daemon=True)
                self._beat.start()

    def _heartbeat(self, every_s: float) -> None:
        while not self._stop.wait(every_s):
            with self._lock:
                if self._name is None:
                    continue
                text = f"{self._name} ... {time.perf_counter() - self._t0:.0f} s"
                if self._status is not None:
                    self._status.update(text)
                else:
                    self._console.print(f"  [dim]....[/dim] {text}")

    def __call__(self, name: str) -> None:
        with self._lock:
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
        self._stop.set()
        with self._lock:
            self._finish()

    def __enter__(self) -> "StageProgress":
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        with self._lock:
            if exc[0] is not None and self._status is not None:
                self._status.stop()
                self._status = None
                self._name = None
            self._finish()
