"""Exports of the bundle model to other engines: Unreal Landscape (unreal.py), one glTF
scene (gltf_scene.py), Godot Terrain3D maps (godot.py). Each reads the bundle model
only and writes its output atomically (common.py)."""
