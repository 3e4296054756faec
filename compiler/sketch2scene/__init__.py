"""Sketch2Scene compiler: scene-understanding outputs or a sketch -> a Unity-ready bundle."""

__version__ = "0.1.0"
