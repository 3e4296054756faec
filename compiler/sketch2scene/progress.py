"""Terminal progress for long builds: one line per stage with its time, nothing with
--quiet. The library only calls `stage(name)`.

A stage that runs long says so at least every `heartbeat_s` seconds, naming the numba
kernel being compiled, if any (on the first run after an install numba compiles the
kernels, then caches them). The heartbeat lines come from a small
child process, because a kernel or a numpy call can hold the GIL for seconds and a
thread of this process could not print meanwhile."""
from __future__ import annotations

import subprocess
import sys
import threading
import time

HEARTBEAT_S = 1.5  # a line at least this often while a stage runs

# The child: reads "stage NAME", "note TEXT" and "printed" lines on stdin, writes a
# heartbeat line to its stderr (the parent's stream) when nothing was printed for
# `interval` seconds; ends when the parent closes the pipe or exits.
_CHILD = r"""
import os, select, sys, time
interval = float(sys.argv[1])
tty = sys.argv[2] == "1"  # on a terminal one line is rewritten in place
stage, note, t0 = None, "", 0.0
last = time.monotonic()
buf = b""
fd = sys.stdin.fileno()
while True:
    ready, _, _ = select.select([fd], [], [], 0.1)
    if ready:
        chunk = os.read(fd, 65536)
        if not chunk:
            break
        buf += chunk
        while b"\n" in buf:
            line, buf = buf.split(b"\n", 1)
            kind, _, value = line.decode("utf-8", "replace").partition(" ")
            now = time.monotonic()
            if kind == "stage":
                stage, note, t0, last = value or None, "", now, now
            elif kind == "note":
                note = value
            elif kind == "printed":
                last = now
    now = time.monotonic()
    if stage is not None and now - last >= interval:
        text = f"  ...  {stage} {now - t0:.0f} s{note}"
        os.write(2, (f"\r\x1b[K{text}" if tty else text + "\n").encode())
        last = now
"""


def _kernel_name(ev) -> str | None:
    """module.function of a kernel of this package, None for numba's own helpers."""
    func = getattr(ev.data.get("dispatcher"), "py_func", None)
    module = getattr(func, "__module__", "") or ""
    if not module.startswith("sketch2scene."):
        return None
    return f"{module.rsplit('.', 1)[-1]}.{func.__name__}"


class _KernelCompiles:
    """Which of our numba kernels are being compiled, from numba's compile events;
    on_change(name or None) is called when the outermost one changes."""

    def __init__(self, on_change):
        self._active: list[str | None] = []
        self._on_change = on_change
        self._listener = None
        try:
            from numba.core import event
        except ImportError:  # no numba: nothing to watch
            return
        outer = self

        class Listener(event.Listener):
            def on_start(self, ev):
                before = outer.current()
                outer._active.append(_kernel_name(ev))
                if outer.current() != before:
                    outer._on_change(outer.current())

            def on_end(self, ev):
                before = outer.current()
                name = _kernel_name(ev)
                if name in outer._active:
                    outer._active.remove(name)
                if outer.current() != before:
                    outer._on_change(outer.current())

        self._event = event
        self._listener = Listener()
        event.register("numba:compile", self._listener)

    def current(self) -> str | None:
        return next((name for name in self._active if name is not None), None)

    def close(self) -> None:
        if self._listener is not None:
            self._event.unregister("numba:compile", self._listener)
            self._listener = None


class StageProgress:
    """Callable as on_stage(name): ends the running stage, starts the next."""

    def __init__(self, quiet: bool = False, stream=None, heartbeat_s: float = HEARTBEAT_S):
        self.quiet = quiet
        self.stream = stream or sys.stderr
        self._name: str | None = None
        self._t0 = 0.0
        self._console = None
        self._lock = threading.RLock()
        self._child = None
        self._tty = False
        self._kernels = None
        if quiet:
            return
        # The child first, so that the heartbeat runs while the rest is imported.
        try:
            fileno = self.stream.fileno()
        except (AttributeError, OSError, ValueError):
            fileno = None
        if fileno is not None:
            self.stream.flush()
            self._tty = self.stream.isatty()
            self._child = subprocess.Popen([sys.executable, "-S", "-c", _CHILD, str(heartbeat_s), "1" if self._tty else "0"],
                                           stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=fileno, close_fds=True)
        from rich.console import Console

        self._console = Console(file=self.stream, highlight=False, soft_wrap=True)

    def _send(self, line: str) -> None:
        if self._child is None:
            return
        try:
            self._child.stdin.write((line.replace("\n", " ") + "\n").encode())
            self._child.stdin.flush()
        except (BrokenPipeError, OSError, ValueError):
            self._child = None

    def _kernel_changed(self, name: str | None) -> None:
        with self._lock:
            self._send(f"note , compiling numba kernel {name} (first run only: cached afterwards)" if name else "note ")

    def __call__(self, name: str) -> None:
        with self._lock:
            self._finish()
            self._name, self._t0 = name, time.perf_counter()
            self._send(f"stage {name}")
            if self._kernels is None and self._console is not None:
                self._kernels = _KernelCompiles(self._kernel_changed)  # imports numba: after the stage line

    def _finish(self) -> None:
        self._send("stage ")
        if self._name is not None and self._console is not None:
            if self._tty:
                self.stream.write("\r\x1b[K")  # over the heartbeat line
            self._console.print(f"  [green]done[/green] {self._name:<10} {time.perf_counter() - self._t0:7.2f} s")
            self.stream.flush()
        self._name = None

    def close(self) -> None:
        """End the last stage's line and stop the heartbeat."""
        with self._lock:
            self._finish()
            if self._kernels is not None:
                self._kernels.close()
                self._kernels = None
            if self._child is not None:
                child, self._child = self._child, None
                try:
                    child.stdin.close()
                except OSError:
                    pass
                try:
                    child.wait(5)
                except subprocess.TimeoutExpired:
                    child.kill()
                    child.wait()

    def __enter__(self) -> "StageProgress":
        return self

    def __exit__(self, *exc) -> None:
        with self._lock:
            if exc[0] is not None:
                self._name = None  # a failed stage is not "done"
        self.close()
