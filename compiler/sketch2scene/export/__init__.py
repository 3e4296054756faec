"""The export layer: writers that read the bundle model only (never the compiler's
stages) and write their output atomically (common.py).

- previews/: the pictures in every bundle's previews/ (maps, an isometric render,
  the contact sheet)
- usd.py: OpenUSD stage (usd_check.py: usd-core's validators on it)
- unreal.py (unreal_spawn.py): Unreal Landscape folder
- gltf_scene.py: one glTF scene (Godot, Blender, three.js); godot.py: Terrain3D maps
"""
