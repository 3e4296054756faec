"""The procedural world and its renderer, shared by the sketch front and the
synthetic ground truth.

A `World` is a square height grid with terrain classes, a water level and its
objects (buildings, trees, bridge decks) as exact shapes; `render` ray-casts it
into what a concept image, its depth and its labels would be. Both depend on
numpy, scipy and trimesh only: nothing here imports the compiler's terrain,
objects or geometry code, so the worlds that test the compiler share no code
with it.
"""
