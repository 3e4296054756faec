"""numba plumbing: where compiled kernels are cached, and the decorator of the
package's parallel kernels. numba itself is imported only when a kernel is made."""
from __future__ import annotations

import os


def configure_cache() -> None:
    """numba caches compiled kernels beside the package or in the user's cache folder
    and fails at import ("no locator available") when neither is writable (a system
    install run by another user, no HOME). Then the kernels are cached in a private
    temporary folder for this process instead, with no message. Does nothing when
    NUMBA_CACHE_DIR is set."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    here = os.path.dirname(os.path.abspath(__file__))

    def writable(folder: str) -> bool:
        while folder and not os.path.isdir(folder):
            parent = os.path.dirname(folder)
            if parent == folder:
                return False
            folder = parent
        return os.access(folder, os.W_OK | os.X_OK)

    home = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    if writable(os.path.join(here, "__pycache__")) or (home.startswith("/") and writable(home)):
        return
    import atexit
    import shutil
    import tempfile

    try:
        folder = tempfile.mkdtemp(prefix="sketch2scene-numba-")
    except OSError:
        return
    os.environ["NUMBA_CACHE_DIR"] = folder
    atexit.register(shutil.rmtree, folder, True)


def parallel_kernel(fn):
    """numba-compile fn with parallel prange loops, cached on disk. Loop fusion is
    off: numba cannot see through indirect indices, and fusing two loops where the
    second writes what the first reads (a Jacobi sweep) would race."""
    from numba import njit

    return njit(cache=True, parallel={"fusion": False})(fn)
