"""Large worlds: a grid of terrain tiles planned first, then compiled tile by tile
(one Dask task each) and published as a tiled world (bundle format 1.1,
`bundle.tiles`).

- `plan`: the grid (tile count, tile resolution R = 2^n + 1, alphamap and detail
  resolutions, the margin each tile is compiled with) from the options.
- `sketch`: a sketch's world as a tiled world. The layout (water, roads, lots,
  relief, objects) is built once on the sketch's coarse world grid, with the one
  height range of the whole world; each tile then samples the world's height
  function at exactly the world-grid vertices it owns (a deterministic function of
  world coordinates: neighbours agree on their shared edge bit for bit) and compiles
  its splat and details over a margin, so no tile needs another's arrays.
- `scenes`: a folder of scene folders as a tiled world, one scene per tile placed by
  its camera: each scene compiled over its cell (pass 1), the shared edges set to the
  neighbours' consensus and blended into the tiles (pass 2).
- `schedule`: the tiles as Dask tasks (a LocalCluster by default, or a scheduler's
  address), written atomically by `bundle.tiles.write_tile`, the manifest last by
  `write_world`; `--resume` skips the complete tiles of an interrupted build.
- `batch`: many independent scenes or sketches, one task and one bundle each.
"""
