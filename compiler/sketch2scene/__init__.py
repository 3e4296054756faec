"""Sketch2Scene compiler: scene-understanding outputs or a sketch -> a Unity-ready bundle."""

__version__ = "0.1.0"


def _numba_cache_fallback() -> None:
    """numba caches compiled kernels beside the package or in the user's cache folder
    and fails at import ("no locator available") when neither is writable (a system
    install run by another user, no HOME). Then the kernels are cached in a private
    temporary folder for this process instead, with no message."""
    import os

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


_numba_cache_fallback()
