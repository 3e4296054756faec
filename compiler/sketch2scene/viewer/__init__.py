"""`sketch2scene view`: the bundle in 3D in a browser page served on localhost, read
from the bundle's own files (terrain with its splat, water, prefabs, trees, the build
report's numbers), with three.js vendored at install (nothing fetched at run time),
and a headless Chromium screenshot of the same page."""
from .server import ViewerServer, find_three
from .shot import find_chromium, screenshot

__all__ = ["ViewerServer", "find_three", "find_chromium", "screenshot"]
