"""The tiled and batch commands: `sketch --tiles`, `compile --tiles`, `batch`
(the CLI parses the arguments; these call the library)."""
from __future__ import annotations

import json
import sys
import time
from dataclasses import replace
from pathlib import Path

from ..defaults import DEFAULT_TILE_RESOLUTION
from ..errors import Problem, S2SError, fail
from .plan import check_tile_resolution, parse_tiles


def _say(quiet: bool):
    def say(line: str) -> None:
        if not quiet:
            print(line, flush=True)

    return say


def _save_run(path: str | None, run, timings: dict[str, float]) -> None:
    """What the build did, outside the world (the world is the same bytes however
    it was scheduled): stage seconds, per-tile seconds, tiles compiled and reused."""
    if not path:
        return
    doc = {"timings_s": {k: round(v, 6) for k, v in {**timings, **run.timings_s}.items()},
           "tile_s": run.tile_s, "computed": [list(ix) for ix in run.computed], "reused": [list(ix) for ix in run.reused],
           "workers": run.workers, "scheduler": run.scheduler}
    Path(path).write_text(json.dumps(doc, indent=2, sort_keys=True) + "\n")


def sketch_tiled(args, opts, compile_opts, cluster=None) -> int:
    """`sketch BIG.png -o WORLD --tiles NxM [--tile-resolution R]` (cluster: a
    schedule.Cluster to use instead of connecting)."""
    from ..sketch.files import load_sketch
    from .schedule import build_world, release_memory, sketch_tile_task
    from .sketch import plan_sketch_world

    count = parse_tiles(args.tiles)
    r = check_tile_resolution(args.tile_resolution or DEFAULT_TILE_RESOLUTION)
    for flag, given in (("--via-image", opts.via_image), ("--keep-scene", args.keep_scene), ("--watch", args.watch),
                        ("--heightmap-resolution", args.heightmap_resolution), ("--heightmap-format", args.heightmap_format)):
        if given:
            raise fail("S2S-E901", f"{flag} is for one terrain; a tiled world takes --tile-resolution (and the direct route)")
    say = _say(args.quiet)
    t0 = time.perf_counter()
    say(f"reading {args.sketch}")
    sketch = load_sketch(Path(args.sketch), opts, Path(args.legend) if args.legend else None,
                         Path(args.channels) if args.channels else None)
    say(f"planning {count[0]}x{count[1]} tiles of {r}^2 over {opts.terrain_size_m:g} m (layout grid {opts.grid_resolution})")
    planned = plan_sketch_world(sketch, opts, compile_opts, count, r, on_stage=lambda s: say(f"  {s}"))
    plan = planned.source.plan
    say(f"  world {plan.world_resolution[0]}x{plan.world_resolution[1]} heights, {plan.cell_m[0]:.3f} m cells, "
        f"height range {planned.spec.size_m[1]:.2f} m from y {planned.spec.position_m[1]:.2f}, "
        f"{len(planned.spec.trees)} trees, {len(planned.spec.prefabs)} prefabs")
    timings = {"plan": time.perf_counter() - t0}
    release_memory()  # the plan's temporaries, before the workers start beside this process
    run = build_world(Path(args.output), planned.spec, sketch_tile_task, planned.source, workers=args.workers,
                      scheduler=args.scheduler, resume=args.resume, progress=say, cluster=cluster)
    _warn(planned.warnings + run.warnings)
    _save_run(args.timings, run, timings)
    return 0


def compile_tiled(args, compile_opts, cluster=None) -> int:
    """`compile SCENE_DIR -o WORLD --tiles NxN`: the scene compiled as one terrain
    (it must fit in memory: at most 4097^2 heights), then cut into tiles
    (bundle.tiles.split_bundle) that the workers encode and write."""
    from ..bundle.tiles import split_bundle
    from ..pipeline import compile_folder
    from .schedule import build_world, data_tile_task

    count = parse_tiles(args.tiles)
    if count[0] != count[1]:
        raise fail("S2S-E160", "a scene folder's square terrain splits into N x N tiles only", actual=args.tiles)
    terrain = compile_opts.terrain
    if args.tile_resolution is not None:
        r = check_tile_resolution(args.tile_resolution)
        whole = count[0] * (r - 1) + 1
        if whole > 4097:
            raise fail("S2S-E160", f"{args.tiles} tiles of {r} heights make a {whole}^2 terrain; a scene folder compiles "
                                   "as one terrain of at most 4097^2 (use fewer or smaller tiles)", actual=whole)
        terrain = replace(terrain, heightmap_resolution=whole)
    say = _say(args.quiet)
    t0 = time.perf_counter()
    say(f"compiling {args.scene} as one terrain, then {count[0]}x{count[1]} tiles")
    result = compile_folder(Path(args.scene), replace(compile_opts, terrain=terrain), on_stage=lambda s: say(f"  {s}"))
    try:
        spec, tiles = split_bundle(result.bundle, count)
    except ValueError as e:
        raise fail("S2S-E160", f"the compiled terrain does not split into {args.tiles} tiles: {e}; "
                               "choose --tile-resolution (or --heightmap-resolution N(R-1)+1)", actual=args.tiles) from e
    timings = {"compile": time.perf_counter() - t0}
    per_tile = {t.index: t for t in tiles}
    run = build_world(Path(args.output), spec, data_tile_task, None, workers=args.workers, scheduler=args.scheduler,
                      resume=args.resume, progress=say, per_tile=per_tile, cluster=cluster)
    _warn(list(result.warnings))
    _save_run(args.timings, run, timings)
    return 0


def compile_scenes_tiled(args, compile_opts, cluster=None) -> int:
    """`compile WORLD_SCENES_DIR -o WORLD`: a folder of scene folders, each compiled
    to the tile its camera places (tiles.scenes)."""
    from .scenes import build_scene_world

    if args.tiles:
        raise fail("S2S-E901", "a folder of scene folders tiles the world by the scenes' cameras; --tiles is for one "
                               "scene folder", actual=args.tiles)
    for flag, given in (("--heightmap-format", getattr(args, "heightmap_format", None)), ("--watch", getattr(args, "watch", False))):
        if given:
            raise fail("S2S-E901", f"{flag} is for one terrain, not a world of scene folders")
    r = args.tile_resolution or compile_opts.terrain.heightmap_resolution
    say = _say(args.quiet)
    run, warnings, timings = build_scene_world(Path(args.scene), Path(args.output), compile_opts, tile_resolution=r,
                                               workers=args.workers, scheduler=args.scheduler, resume=args.resume,
                                               progress=say, cluster=cluster)
    _warn(warnings)
    _save_run(args.timings, run, timings)
    return 0


def _warn(warnings: list[Problem]) -> None:
    from ..summary import group_warnings

    for line in group_warnings([replace(w, file=None) for w in warnings], False):
        print(line, file=sys.stderr)


# ------------------------------------------------------------------- batch

SKETCH_SUFFIXES = (".png", ".jpg", ".jpeg", ".npy")


def batch_items(paths: list[str], out: Path) -> list[tuple[str, Path, Path]]:
    """(kind, input, output bundle) per input: a folder is a scene folder, a picture
    or .npy a sketch; each bundle is OUT/<name> (names must be unique)."""
    items, seen = [], {}
    for p in paths:
        path = Path(p)
        if path.is_dir():
            kind = "scene"
        elif path.is_file() and path.suffix.lower() in SKETCH_SUFFIXES:
            kind = "sketch"
        else:
            raise fail("S2S-E910", "a batch input must be a scene folder or a sketch (.png, .jpg, .npy)", file=str(path))
        name = path.name if kind == "scene" else path.stem
        if name in seen:
            raise fail("S2S-E901", f"two batch inputs would write the same bundle {out / name}: {seen[name]} and {path}",
                       file=str(path))
        seen[name] = path
        items.append((kind, path.absolute(), (out / name).absolute()))
    return items


def batch_task(kind: str, src: str, dst: str, sketch_opts, compile_opts) -> dict:
    """One Dask task: one scene folder or sketch -> one bundle (written atomically by
    bundle.writer.write_bundle). Returns a summary; raises on failure."""
    from ..bundle.writer import write_bundle

    t0 = time.perf_counter()
    if kind == "scene":
        from ..pipeline import compile_folder

        bundle = compile_folder(Path(src), compile_opts).bundle
    else:
        from ..sketch.build import compile_sketch
        from ..sketch.files import load_sketch

        bundle = compile_sketch(load_sketch(Path(src), sketch_opts), sketch_opts, compile_opts).compile.bundle
    write_bundle(bundle, Path(dst))
    return {"input": src, "output": dst, "seconds": round(time.perf_counter() - t0, 3),
            "warnings": len(bundle.report.get("warnings", []))}


def batch(args, sketch_opts, compile_opts) -> int:
    """`batch SCENES... -o OUT`: one task and one bundle per input."""
    from .schedule import TASK_RETRIES, _dask, connect

    distributed = _dask()
    out = Path(args.output)
    items = batch_items(args.inputs, out)
    say = _say(args.quiet)
    todo = [it for it in items if not (args.resume and (it[2] / "manifest.json").is_file())]
    if len(todo) < len(items):
        say(f"{len(items) - len(todo)} bundle(s) already in {out}: kept (--resume)")
    out.mkdir(parents=True, exist_ok=True)
    failed: list[Problem] = []
    if todo:
        cluster = connect(args.workers, args.scheduler)
        try:
            say(f"batch: {len(todo)} input(s) on {cluster.n_workers()} worker(s) at {cluster.address}"
                + (f"; dashboard {cluster.dashboard}" if cluster.dashboard else ""))
            futures = {cluster.client.submit(batch_task, kind, str(src), str(dst), sketch_opts, compile_opts,
                                             retries=TASK_RETRIES, pure=False, key=f"batch-{n}-{dst.name}"): (src, dst)
                       for n, (kind, src, dst) in enumerate(todo)}
            for n, fut in enumerate(distributed.as_completed(futures), start=1):
                src, dst = futures[fut]
                try:
                    got = fut.result()
                    say(f"  {n}/{len(todo)} {src.name} -> {dst} in {got['seconds']:.1f} s")
                except S2SError as e:
                    failed += [replace(p, file=p.file or str(src)) for p in e.problems]
                    say(f"  {n}/{len(todo)} {src.name} FAILED")
                except Exception as e:  # noqa: BLE001 - one bad input does not stop the batch
                    failed.append(Problem("S2S-E164", f"{type(e).__name__}: {e}", file=str(src)))
                    say(f"  {n}/{len(todo)} {src.name} FAILED")
        finally:
            cluster.close()
    if failed:
        raise S2SError([Problem("S2S-E164", f"{len({p.file for p in failed})} of {len(items)} input(s) failed; "
                                            "the others were written", file=str(out)), *failed])
    say(f"wrote {len(todo)} bundle(s) into {out}")
    return 0
