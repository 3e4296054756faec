"""Sketch2Scene compiler: scene-understanding outputs or a sketch -> a Unity-ready bundle."""

__version__ = "0.1.0"

from .jit import configure_cache  # noqa: E402  (before any kernel is compiled)

configure_cache()
