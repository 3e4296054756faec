"""Command line: parses arguments and calls the library, nothing more.

Exit codes: 0 success, 1 invalid input or bundle (problems printed with codes),
2 usage error.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Sequence

from . import __version__
from .errors import Problem, S2SError


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # usage errors exit 2 with the code
        self.print_usage(sys.stderr)
        print(f"S2S-E901 Usage: {message}", file=sys.stderr)
        raise SystemExit(2)


def _print_problems(problems: list[Problem], as_json: bool, out=None) -> None:
    out = out or sys.stdout
    if as_json:
        errors = [p for p in problems if p.is_error]
        json.dump({"valid": not errors, "problems": [p.as_dict() for p in problems]}, out, indent=2, sort_keys=True)
        out.write("\n")
    else:
        for p in problems:
            print(p.format(), file=out)


def cmd_validate(args) -> int:
    """`sketch2scene validate BUNDLE`: every problem of a bundle or world; 1 when one is an error."""
    from .bundle.validate import validate_bundle

    problems = validate_bundle(Path(args.bundle))
    errors = [p for p in problems if p.is_error]
    _print_problems(problems, args.json)
    if not args.json:
        print(f"{args.bundle}: {'valid' if not errors else f'INVALID, {len(errors)} error(s)'}")
    return 1 if errors else 0


def cmd_info(args) -> int:
    """`sketch2scene info BUNDLE`: the summary of a bundle or world (--json: as JSON)."""
    from .bundle.reader import read_bundle
    from .bundle.tiles import is_world_folder, read_world
    from .summary import bundle_summary, format_summary, format_world_summary, world_summary

    if is_world_folder(Path(args.bundle)):
        summary = world_summary(read_world(Path(args.bundle)))
        print(json.dumps(summary, indent=2, sort_keys=True) if args.json else format_world_summary(summary))
        return 0
    summary = bundle_summary(read_bundle(Path(args.bundle)))
    if args.json:
        print(json.dumps(summary, indent=2, sort_keys=True))
    else:
        print(format_summary(summary))
    return 0


def cmd_codes(args) -> int:
    """`sketch2scene codes`: the error-code table; --write regenerates it and the C# table."""
    import difflib

    from .errors import codes_csharp, codes_document
    from .jsonio import schemas_dir

    if not args.write:
        sys.stdout.write(codes_document())
        return 0
    root = schemas_dir().parent
    targets = [(schemas_dir() / "error-codes.json", codes_document())]
    cs = root / "unity_package" / "Runtime" / "Core" / "ErrorCodes.cs"
    if cs.parent.is_dir():
        targets.append((cs, codes_csharp()))
    changed = 0
    for path, text in targets:
        old = path.read_text("utf-8") if path.is_file() else ""
        if old == text:
            print(f"{path}: up to date")
            continue
        rel = path.relative_to(root).as_posix()
        sys.stdout.writelines(difflib.unified_diff(old.splitlines(True), text.splitlines(True), f"a/{rel}", f"b/{rel}"))
        path.write_text(text, "utf-8")
        print(f"{path}: written")
        changed += 1
    if not changed:
        print("nothing to write: the code tables match errors.py")
    return 0


def cmd_example(args) -> int:
    """Refuses, with the code `validate` would report, what it cannot build: checked
    before building, and the built bundle validated before it replaces anything."""
    import tempfile

    from .bundle.writer import check_output, serialize, write_files
    from .examples import example_bundle
    from .bundle.validate import validate_bundle

    r, n = args.resolution, args.layers
    if not (33 <= r <= 4097 and (r - 1) & (r - 2) == 0):
        raise S2SError(Problem("S2S-E020", "--resolution must be 2^n+1 in 33..4097 (33, 65, 129, ..., 4097); nothing was written",
                               actual=r, expected="2^n+1 in 33..4097"))
    if not 1 <= n <= 32:
        raise S2SError(Problem("S2S-E003", "--layers must be 1..32 (a bundle holds at most 8 RGBA splatmaps); nothing was written",
                               pointer="/terrain/layers", actual=n, expected="1..32"))
    out = Path(args.output)
    check_output(out)
    bundle = example_bundle(resolution=r, n_layers=n, seed=args.seed)
    _heightmap_copies(args, bundle)
    files = serialize(bundle)
    with tempfile.TemporaryDirectory(prefix="s2s-example-") as tmp:
        write_files(files, Path(tmp) / "bundle")
        problems = [p for p in validate_bundle(Path(tmp) / "bundle") if p.is_error]
    if problems:
        raise S2SError(problems)
    write_files(files, out)
    print(f"wrote example bundle {args.output}")
    return 0


def _compile_options(args):
    from .defaults import CompileOptions, TerrainOptions

    terrain = TerrainOptions()
    for name in ("heightmap_resolution", "alphamap_resolution", "water_depth_m"):
        value = getattr(args, name, None)
        if value is not None:
            setattr(terrain, name, value)
    from .defaults import ObjectOptions

    objects = ObjectOptions(categories_path=args.categories, assets_catalog=args.assets)
    return CompileOptions(terrain=terrain, objects=objects, textures_catalog=args.textures, seed=args.seed, strict=args.strict)


def _check_resolutions(args) -> None:
    r, a = args.heightmap_resolution, args.alphamap_resolution
    if r is not None and not (33 <= r <= 4097 and (r - 1) & (r - 2) == 0):
        raise SystemExit(_usage(f"--heightmap-resolution must be 2^n+1 in 33..4097 (a Unity terrain heightmap), got {r}; "
                                "for Unreal's Landscape sizes (505, 1009, 2017, 4033, 8129) build at 2^n+1 and run "
                                "`sketch2scene export-unreal`, which resamples"))
    if a is not None and not (16 <= a <= 4096 and a & (a - 1) == 0):
        raise SystemExit(_usage(f"--alphamap-resolution must be a power of two in 16..4096, got {a}"))


def _print_warnings(warnings: list[Problem], root: Path | None, verbose: bool) -> None:
    """Warnings grouped and counted (--verbose: each one). A file is named only under
    a folder the user gave (root); files the command made for itself are not named."""
    import dataclasses

    from .summary import group_warnings

    shown = [dataclasses.replace(w, file=(root / w.file).as_posix() if root is not None else None) if w.file else w
             for w in warnings]
    for line in group_warnings(shown, verbose):
        print(line, file=sys.stderr)


def _heightmap_copies(args, bundle) -> None:
    """--heightmap-format: the encodings written beside the RAW16 heightmap."""
    from .bundle.manifest import heightmap_copies_for

    formats = [f for v in (getattr(args, "heightmap_format", None) or []) for f in v.split(",") if f]
    try:
        bundle.terrain.heightmap_copies = heightmap_copies_for(formats)
    except ValueError as exc:
        raise SystemExit(_usage(f"--heightmap-format: {exc}"))


def _add_heightmap_format(parser) -> None:
    parser.add_argument("--heightmap-format", action="append", metavar="raw16|png16|exr",
                        help="heightmap encodings in the bundle (repeat or comma-separate): raw16 always; png16 adds a 16-bit "
                             "grayscale PNG, exr a 32-bit float EXR in meters (docs/bundle-format.md)")


def _add_dask_options(parser) -> None:
    parser.add_argument("--workers", type=int, help="size of the local Dask cluster, in worker processes (default: this machine's cores)")
    parser.add_argument("--scheduler", metavar="tcp://HOST:8786",
                        help="a running Dask scheduler to send the tasks to instead of a local cluster (its workers must "
                             "see the output folder at the same path)")


def _add_tiles_options(parser, tiles_help: str) -> None:
    parser.add_argument("--tiles", metavar="NxM", help=tiles_help)
    parser.add_argument("--tile-resolution", type=int, help="with --tiles: heights per tile side, 2^n+1 in 33..4097 "
                                                             "(sketch default 1025; compile default: the terrain's, split)")
    _add_dask_options(parser)
    parser.add_argument("--resume", action="store_true", help="with --tiles: go on with an interrupted build, recompiling "
                                                              "only its missing or incomplete tiles")


def cmd_batch(args) -> int:
    """`sketch2scene batch`: many sketches or scene folders, each a bundle, on one Dask cluster."""
    from .defaults import CompileOptions, SketchOptions, sketch_resolutions
    from .tiles.commands import batch

    if not (10.0 <= args.size_m <= 2000.0):
        return _usage(f"--size-m must be in 10..2000 meters, got {args.size_m}")
    grid, render = sketch_resolutions(args.size_m)
    sketch_opts = SketchOptions(view=args.view, terrain_size_m=args.size_m, grid_resolution=grid, render_px=render,
                                seed=args.seed or 0)
    return batch(args, sketch_opts, CompileOptions(seed=args.seed))


def _usage(message: str) -> int:
    print(f"S2S-E901 Usage: {message}", file=sys.stderr)
    return 2


def _write_timings(path: str | None, timings: dict[str, float]) -> None:
    total = sum(timings.values())
    for name, secs in timings.items():
        print(f"  {name:<10} {secs * 1000:9.1f} ms")
    print(f"  {'total':<10} {total * 1000:9.1f} ms")
    _save_timings(path, timings)


def _check_timings(path: str | None) -> None:
    """Before the build: a --timings path that can never be written fails now, not
    after the bundle was published."""
    from .errors import fail

    if path and (Path(path).is_dir() or (Path(path).exists() and not Path(path).is_file())):
        raise fail("S2S-E907", "--timings must name a file, not a folder or a special file", file=str(path))


def _save_timings(path: str | None, timings: dict[str, float]) -> None:
    """Timings live outside the bundle: a bundle is byte-identical for the same inputs."""
    if path:
        Path(path).write_text(json.dumps({k: round(v, 6) for k, v in timings.items()}, indent=2, sort_keys=True) + "\n")


def _snapshot(paths: list[Path], skip: Path | None = None) -> dict[str, tuple[int, int]]:
    """(mtime, size) of each input file; a folder's files, hidden ones and those under
    `skip` (the output, should it lie inside an input folder) excepted."""
    out: dict[str, tuple[int, int]] = {}
    skip = skip.absolute() if skip is not None else None
    for path in paths:
        files = sorted(f for f in path.rglob("*") if f.is_file() and not any(part.startswith(".") for part in
                                                                                f.relative_to(path).parts)) \
            if path.is_dir() else [path]
        for f in files:
            if skip is not None and f.absolute().is_relative_to(skip):
                continue
            try:
                st = f.stat()
            except OSError:
                continue
            out[str(f)] = (st.st_mtime_ns, st.st_size)
    return out


def _watch(args, build, inputs: list[Path]) -> int:
    """build(args) once; with --watch, again whenever an input changes (what changed and
    the time printed; a failed rebuild is reported and the watch goes on); with --serve,
    the bundle served in the viewer, whose page reloads after each rebuild."""
    import time

    if not getattr(args, "watch", False):
        return build(args)
    server = None
    seen = _snapshot(inputs, Path(args.output))
    rc = _build_reporting(args, build)
    try:
        if getattr(args, "serve", False):
            from .viewer import ViewerServer

            if not (Path(args.output) / "manifest.json").is_file():
                return rc or 1
            server = ViewerServer(Path(args.output)).start()
            print(f"viewer: {server.url} (reloads after each rebuild)", flush=True)
        print(f"watching {', '.join(map(str, inputs))} (Ctrl+C stops)", flush=True)
        while True:
            _ctrl_c_stops()
            time.sleep(0.5)
            now = _snapshot(inputs, Path(args.output))
            if now == seen:
                continue
            time.sleep(0.3)  # let an editor finish saving
            now = _snapshot(inputs, Path(args.output))
            changed = sorted(set(now) ^ set(seen) | {k for k in now if k in seen and now[k] != seen[k]})
            seen = now
            print(f"\n{time.strftime('%H:%M:%S')} changed: {', '.join(changed)}; rebuilding", flush=True)
            t0 = time.perf_counter()
            if _build_reporting(args, build) == 0:
                print(f"{time.strftime('%H:%M:%S')} rebuilt {args.output} in {time.perf_counter() - t0:.1f} s", flush=True)
    except KeyboardInterrupt:
        print("stopped watching", file=sys.stderr)
        return 0
    finally:
        if server is not None:
            server.close()


def _ctrl_c_stops() -> None:
    """Ctrl+C is how a watch stops: whatever SIGINT's handler was left as (ignored by
    the process that started us, or replaced by a library during a build), it raises
    KeyboardInterrupt again."""
    import signal

    if signal.getsignal(signal.SIGINT) is not signal.default_int_handler:
        signal.signal(signal.SIGINT, signal.default_int_handler)


def _build_reporting(args, build) -> int:
    """One build of a watch: its problems printed, never raised (the watch goes on)."""
    try:
        return int(build(args) or 0)
    except S2SError as exc:
        _print_problems(exc.problems, False, out=sys.stderr)
        print("build failed; the previous bundle is kept; watching for the next change", file=sys.stderr, flush=True)
        return 1


def _compile_inputs(args) -> list[Path]:
    return [Path(args.scene)] + [Path(p) for p in (args.textures, args.categories, args.assets) if p]


def _sketch_inputs(args) -> list[Path]:
    return [Path(p) for p in (args.sketch, args.legend, args.channels, args.textures, args.categories, args.assets) if p]


def cmd_compile(args) -> int:
    """`sketch2scene compile SCENE -o BUNDLE` (with --watch: on every change of its inputs)."""
    return _watch(args, _compile_once, _compile_inputs(args))


def cmd_sketch(args) -> int:
    """`sketch2scene sketch SKETCH -o BUNDLE` (with --watch: on every change of its inputs)."""
    return _watch(args, _sketch_once, _sketch_inputs(args))


def cmd_styles(args) -> int:
    """`sketch2scene styles`: one line per style preset."""
    from .sketch.world import style_lines

    print("\n".join(style_lines()))
    return 0


class _StyleAction(argparse.Action):
    """--style NAME; `--style list` prints the presets and exits (before the sketch
    and -o are asked for)."""

    def __call__(self, parser, namespace, values, option_string=None):
        if values.strip().lower() == "list":
            cmd_styles(namespace)
            parser.exit(0)
        setattr(namespace, self.dest, values)


def cmd_view(args) -> int:
    """`sketch2scene view BUNDLE`: serve the viewer, or --screenshot one picture."""
    from .viewer import ViewerServer, screenshot

    bundle = Path(args.bundle)
    if args.screenshot:
        from .progress import StageProgress

        w, h = args.size
        with StageProgress(getattr(args, "quiet", False)) as progress:
            progress("screenshot")  # headless Chromium starting and drawing the page
            shot = screenshot(bundle, size_px=(w, h), hide=tuple(args.hide or ()))
        if shot.errors or not shot.pngs:
            raise S2SError([Problem("S2S-E152", f"the viewer page: {e}", file=str(bundle)) for e in shot.errors[:10]]
                           or [Problem("S2S-E152", "the viewer page sent no picture", file=str(bundle))])
        out = Path(args.screenshot)
        tmp = out.with_name(f".{out.name}.tmp")
        tmp.write_bytes(shot.pngs[0])
        tmp.replace(out)
        print(f"wrote {out} ({w} x {h}, layers: {', '.join(l for l in shot.info.get('layers', []) if l not in (args.hide or ()))})")
        return 0
    import time

    try:
        server = ViewerServer(bundle, port=args.port)
    except OSError as exc:
        return _usage(f"cannot serve on port {args.port} ({exc.strerror}); --port 0 picks a free one")
    with server:
        print(f"viewing {bundle} at {server.url} (the page reloads when the bundle is rebuilt; Ctrl+C stops)", flush=True)
        if args.open:
            import webbrowser

            webbrowser.open(server.url)
        try:
            while True:
                time.sleep(3600)
        except KeyboardInterrupt:
            return 0


def _compile_once(args) -> int:
    from .progress import StageProgress

    _check_resolutions(args)
    _check_timings(args.timings)
    with StageProgress(args.quiet) as progress:
        progress("setup")  # the compiler's libraries load under the heartbeat, not in silence
        from .tiles.scenes import is_scene_world

        scene_world = is_scene_world(Path(args.scene))
        if not (scene_world or args.tiles):
            from .bundle.writer import check_output, write_bundle
            from .pipeline import compile_folder

            check_output(Path(args.output))
            result = compile_folder(Path(args.scene), _compile_options(args), on_stage=progress)
            progress("write")
            _heightmap_copies(args, result.bundle)
            write_bundle(result.bundle, Path(args.output))
    if scene_world:
        from .tiles.commands import compile_scenes_tiled

        return compile_scenes_tiled(args, _compile_options(args))
    if args.tiles:
        from .tiles.commands import compile_tiled

        return compile_tiled(args, _compile_options(args))
    _print_warnings(result.warnings, Path(args.scene), args.verbose)
    if not args.quiet:
        print(f"wrote {args.output}")
        _write_timings(None, result.timings_s)
    _save_timings(args.timings, result.timings_s)
    return 0


def _sketch_options(args):
    from .defaults import SketchOptions, sketch_resolutions
    from .sketch.world import parse_relief, resolve_style

    grid, render = sketch_resolutions(args.size_m)
    opts = SketchOptions(view=args.view, azimuth_deg=args.azimuth, elevation_deg=args.elevation,
                         terrain_size_m=args.size_m, grid_resolution=grid,
                         render_px=args.render_px if args.render_px is not None else render,
                         seed=args.seed, prompt=args.prompt or "", via_image=args.via_image, deskew=args.deskew,
                         style=args.style or "")
    try:  # an unknown --style or --relief is a usage error, found before anything is read
        opts.relief = parse_relief(args.relief)
        resolve_style(opts.style, opts.prompt)
    except S2SError as exc:
        _print_problems(exc.problems, False, out=sys.stderr)
        raise SystemExit(2)
    if not (0 < opts.elevation_deg < 90):
        raise SystemExit(_usage(f"--elevation must be in (0, 90), got {opts.elevation_deg}"))
    top = 64000.0 if getattr(args, "tiles", None) else 2000.0  # one terrain, or a world of tiles
    if not (10.0 <= opts.terrain_size_m <= top):
        raise SystemExit(_usage(f"--size-m must be in 10..{top:g} meters, got {opts.terrain_size_m}"))
    if not (128 <= opts.render_px <= 4096):
        raise SystemExit(_usage(f"--render-px must be in 128..4096, got {opts.render_px}"))
    return opts


def _sketch_once(args) -> int:
    from .errors import fail
    from .progress import StageProgress

    _check_resolutions(args)
    _check_timings(args.timings)
    with StageProgress(args.quiet) as progress:
        progress("setup")  # the compiler's libraries load under the heartbeat, not in silence
        opts = _sketch_options(args)
        if not args.tiles:
            from .bundle.writer import check_output, write_bundle
            from .sketch.build import compile_sketch
            from .sketch.files import load_sketch

            check_output(Path(args.output))
            scene_dir = Path(args.keep_scene) if args.keep_scene else None
            if scene_dir is not None and scene_dir.exists() and (not scene_dir.is_dir() or any(scene_dir.iterdir())):
                raise fail("S2S-E902", "--keep-scene folder exists and is not empty; nothing was overwritten",
                           file=str(scene_dir))
            progress("read")
            sketch = load_sketch(Path(args.sketch), opts, Path(args.legend) if args.legend else None,
                                 Path(args.channels) if args.channels else None)
            result = compile_sketch(sketch, opts, _compile_options(args), scene_dir, on_stage=progress)
            progress("write")
            _heightmap_copies(args, result.compile.bundle)
            write_bundle(result.compile.bundle, Path(args.output))
    if args.tiles:
        from .tiles.commands import sketch_tiled

        return sketch_tiled(args, opts, _compile_options(args))
    _print_warnings(result.warnings, scene_dir, args.verbose)
    if not args.quiet:
        bundle = result.compile.bundle
        report = bundle.report["sketch"]
        drawn = ", ".join(f"{v} {k}" for k, v in report["built"].items()) or "nothing"
        print(f"wrote {args.output} (style {report['style']}, from {report['style_source']}; world: {drawn}; "
              f"invented {report['invented'] or 'nothing'}; placed in the bundle: {len(bundle.prefabs)} prefabs, "
              f"{len(bundle.trees)} trees)")
        for role, f in result.fidelity.items():
            print(f"  layout fidelity {role:<9} IoU {f['iou']:.3f} (drawn {f['drawn_m2']:.0f} m2, built {f['built_m2']:.0f} m2)")
        print(f"  previews: {Path(args.output) / 'previews' / 'contact-sheet.png'}")
        _write_timings(None, result.timings_s)
    _save_timings(args.timings, result.timings_s)
    return 0


def cmd_sketch_encode(args) -> int:
    """`sketch2scene sketch-encode`: a sketch read into its one-hot .npy and side file."""
    from .defaults import SketchOptions
    from .sketch.files import load_sketch, write_onehot

    sketch = load_sketch(Path(args.sketch), SketchOptions(deskew=args.deskew), Path(args.legend) if args.legend else None)
    side = write_onehot(sketch, Path(args.output))
    counts = ", ".join(f"{c} {int(m.sum())} px" for c, m in zip(sketch.categories, sketch.masks))
    print(f"wrote {args.output} ({len(sketch.categories)} x {sketch.shape[0]} x {sketch.shape[1]}: {counts}) and {side}")
    for w in sketch.warnings:
        print(w.format(), file=sys.stderr)
    return 0


def cmd_synth(args) -> int:
    """`sketch2scene synth -o DIR`: a synthetic scene folder with its ground truth."""
    from .synth.render import synthesize
    from .synth.world import SynthOptions

    common = dict(size_px=args.size, elevation_deg=args.elevation, azimuth_deg=args.azimuth, seed=args.seed,
                  depth_kind=args.depth_kind, depth_format=args.depth_format, n_buildings=args.buildings,
                  n_trees=args.trees, rotated_buildings=not args.axis_aligned)
    if args.rugged:
        from .synth.rugged import RuggedOptions

        opts = RuggedOptions(water=args.water, **common)
    else:
        opts = SynthOptions(**common)
    if not (0 < opts.elevation_deg < 90):
        return _usage(f"--elevation must be in (0, 90), got {opts.elevation_deg}")
    from .progress import StageProgress

    with StageProgress(getattr(args, "quiet", False)) as progress:
        progress("synthesize")
        synthesize(Path(args.output), opts)
    print(f"wrote synthetic scene {args.output} (ground truth in {Path(args.output) / 'ground_truth'})")
    return 0


def _example_sketch() -> Path:
    """examples/sketches/river-village.png of the repository, or drawn by code when
    the package is installed without it."""
    from .jsonio import schemas_dir
    from .synth.sketches import EXAMPLES, save_sketch

    shipped = schemas_dir().parent / "examples" / "sketches" / "river-village.png"
    if shipped.is_file():
        return shipped
    drawn = Path("build") / "river-village.png"
    drawn.parent.mkdir(parents=True, exist_ok=True)
    save_sketch(drawn, *EXAMPLES["river-village.png"])
    return drawn


def _demo_engine_exports(bundle, out: Path, name: str) -> None:
    """The demo's exports for other engines (docs/unreal.md, docs/gltf-godot.md)."""
    from .export.gltf_scene import export_gltf
    from .export.godot import export_terrain3d
    from .export.unreal import export_unreal

    doc = export_unreal(bundle, out / f"{name}-unreal")
    n = doc["heightmap"]["size"]
    print(f"  unreal: {out / f'{name}-unreal'} ({n}x{n} Landscape, scale {doc['transform']['scale']}; README.md there)")
    counts = export_gltf(bundle, out / f"{name}.glb")
    t3d = export_terrain3d(bundle, out / f"{name}-terrain3d")
    print(f"  gltf: {out / f'{name}.glb'} ({counts['terrain_tiles']} terrain tiles, {counts['prefabs']} prefabs, "
          f"{counts['trees']} instanced trees); Terrain3D maps {out / f'{name}-terrain3d'} {t3d['size_px']} px")


def cmd_demo(args) -> int:
    """The main job on the embedded defaults: the example sketch and one synthetic
    scene, each through build -> validate -> USD export (checked) -> previews."""
    print("sketch2scene demo: the example sketch and a synthetic scene -> bundles, validated, USD, previews", flush=True)
    from .progress import StageProgress

    with StageProgress() as progress:
        progress("import")  # numpy, scipy, OpenCV, usd-core, numba: seconds on a cold disk
        from .bundle.writer import write_bundle
        from .defaults import SketchOptions
        from .pipeline import compile_folder
        from .sketch.build import compile_sketch
        from .sketch.files import load_sketch
        from .summary import bundle_summary, format_summary
        from .synth.render import synthesize
        from .synth.world import SynthOptions
        from .export.usd_check import usd_validation_errors
        from .export.usd import export_usd
        from .bundle.validate import validate_bundle

    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    sketch_path = Path(args.sketch) if args.sketch else _example_sketch()
    results = []
    print(f"1/2 sketch {sketch_path} -> {out / 'sketch-bundle'}", flush=True)
    with StageProgress() as progress:
        progress("read")
        opts = SketchOptions(seed=args.seed, prompt="a village by a river")
        sk = compile_sketch(load_sketch(sketch_path, opts), opts, on_stage=progress)
        progress("write")
        write_bundle(sk.compile.bundle, out / "sketch-bundle")
    for role, f in sk.fidelity.items():
        print(f"    layout fidelity {role:<9} IoU {f['iou']:.3f}")
    results.append(("sketch", out / "sketch-bundle", sk.compile.bundle))
    scene_dir = out / "synthetic-scene"
    print(f"2/2 synthetic scene {scene_dir} -> {out / 'synthetic-bundle'}", flush=True)
    with StageProgress() as progress:
        progress("synthesize")
        synthesize(scene_dir, SynthOptions(size_px=args.size, seed=args.seed))
        result = compile_folder(scene_dir, on_stage=progress)
        progress("write")
        write_bundle(result.bundle, out / "synthetic-bundle")
    results.append(("synthetic", out / "synthetic-bundle", result.bundle))
    failed = False
    for name, path, bundle in results:
        usd_path = out / f"{name}.usdc"
        with StageProgress() as progress:
            progress(f"validate {name}")
            problems = validate_bundle(path)
            progress(f"usd {name}")
            export_usd(bundle, usd_path)
            usd_errors = usd_validation_errors(usd_path)
        print(f"\n{name}: {path} {'valid' if not problems else f'{len(problems)} problem(s)'}; "
              f"{usd_path} ({'pxr.UsdValidation: no errors' if not usd_errors else f'{len(usd_errors)} USD error(s)'})")
        for p in problems:
            print(p.format())
        for e in usd_errors:
            print(e)
        failed |= bool(problems or usd_errors)
        with StageProgress() as progress:
            progress(f"engines {name}")  # Unreal, glTF and Terrain3D exports: seconds each
            _demo_engine_exports(bundle, out, name)
        print(format_summary(bundle_summary(bundle)))
        print(f"  look at: {path / 'previews' / 'contact-sheet.png'}; in 3D: sketch2scene view {path}")
    print(f"\nthe sketch: {sketch_path}; the synthetic concept image: {scene_dir / 'image.png'}")
    return 1 if failed else 0


def cmd_understand(args) -> int:
    """`sketch2scene understand IMAGE -o SCENE`: a concept image into a scene folder with local models."""
    from .defaults import UnderstandOptions
    from .errors import fail
    from .progress import StageProgress
    from .understand.files import load_image, write_scene

    opts = UnderstandOptions(azimuth_deg=args.azimuth, elevation_deg=args.elevation, pixel_size_m=args.pixel_size,
                             device=args.device, detector_threshold=args.threshold, inpaint_steps=args.inpaint_steps,
                             seed=args.seed)
    if args.categories:
        opts.categories = tuple(c.strip() for c in args.categories.split(",") if c.strip())
    if not (0 < opts.elevation_deg < 90) or not (0 < opts.pixel_size_m <= 1000):
        return _usage("--elevation must be in (0, 90) and --pixel-size in (0, 1000]")
    if (args.detector is None) != (args.segmenter is None):
        return _usage("--detector and --segmenter go together (boxes from one, masks from the other)")
    out = Path(args.output)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise fail("S2S-E902", "output folder exists and is not empty; nothing was overwritten", file=str(out))
    rgb = load_image(Path(args.image))
    from .understand.models import DepthModel, Detector, Inpainter, Segmenter, pick_device
    from .understand.run import understand_image

    with StageProgress(args.quiet) as progress:
        progress("models")
        device = pick_device(opts.device)
        depth_model = DepthModel(Path(args.depth_model), device)
        detector = Detector(Path(args.detector), device) if args.detector else None
        segmenter = Segmenter(Path(args.segmenter), device) if args.segmenter else None
        inpainter = Inpainter(Path(args.inpainter), device, opts.inpaint_steps, opts.seed) if args.inpainter else None
        scene = understand_image(rgb, opts, depth_model, detector, segmenter, inpainter, on_stage=progress)
        progress("write")
        write_scene(out, scene.scene_doc, scene.reference, scene.basemap, scene.depth, scene.labels, scene.instances)
    for w in scene.warnings:
        print(w.format(), file=sys.stderr)
    if not args.quiet:
        print(f"wrote scene {out} ({len(scene.instances)} instances, classes {', '.join(scene.classes)}); "
              f"next: sketch2scene compile {out} -o BUNDLE")
    return 0


def cmd_export_usd(args) -> int:
    """`sketch2scene export-usd BUNDLE -o OUT.usd[a|c|z]`."""
    from .bundle.reader import read_bundle
    from .export.usd_check import usd_validation_errors
    from .defaults import UsdOptions
    from .export.usd import export_usd

    if args.terrain_lod < 0 or args.tile_quads < 1 or args.texel_m <= 0:
        return _usage("--terrain-lod must be >= 0, --tile-quads >= 1, --texel-m > 0")
    opts = UsdOptions(up_axis=args.up_axis, terrain_lod=args.terrain_lod, tile_quads=args.tile_quads, texel_m=args.texel_m)
    from .bundle.tiles import is_world_folder, read_world
    from .progress import StageProgress

    with StageProgress(getattr(args, "quiet", False)) as progress:
        progress("read")
        source = read_world(Path(args.bundle)) if is_world_folder(Path(args.bundle)) else read_bundle(Path(args.bundle))
        progress("usd")
        counts = export_usd(source, Path(args.output), opts)
        if args.check:
            progress("check")
            errors = usd_validation_errors(Path(args.output))
    print(f"wrote {args.output}: " + ", ".join(f"{v} {k}" for k, v in counts.items()))
    if args.check:
        for e in errors:
            print(e, file=sys.stderr)
        print(f"usd validation: {'no errors' if not errors else f'{len(errors)} error(s)'}")
        return 1 if errors else 0
    return 0


def cmd_export_unreal(args) -> int:
    """`sketch2scene export-unreal BUNDLE -o DIR`: an Unreal Landscape import folder."""
    from .bundle.reader import read_bundle
    from .defaults import UnrealOptions
    from .export.unreal import LANDSCAPE_SIZES, export_unreal

    if args.size is not None and args.size not in LANDSCAPE_SIZES:
        return _usage(f"--size must be one of Unreal's recommended Landscape sizes {sorted(LANDSCAPE_SIZES)}, got {args.size}")
    from .progress import StageProgress

    with StageProgress(getattr(args, "quiet", False)) as progress:
        progress("read")
        bundle = read_bundle(Path(args.bundle))
        progress("unreal")
        doc = export_unreal(bundle, Path(args.output), UnrealOptions(size=args.size))
    n, tr = doc["heightmap"]["size"], doc["transform"]
    print(f"wrote {args.output}: {n}x{n} Landscape heightmap, {len(doc['weightmaps'])} weight maps; "
          f"location {tr['location_cm']} cm, scale {tr['scale']} (see README.md there)")
    return 0


def cmd_export_gltf(args) -> int:
    """`sketch2scene export-gltf BUNDLE -o OUT.glb`."""
    from .bundle.reader import read_bundle
    from .defaults import GltfSceneOptions
    from .export.gltf_scene import export_gltf
    from .export.godot import export_terrain3d

    if not str(args.output).lower().endswith(".glb"):
        return _usage(f"-o must name a .glb file, got {args.output}")
    if args.terrain_lod < 0 or args.tile_quads < 1 or args.tile_quads > 254:
        return _usage("--terrain-lod must be >= 0 and --tile-quads in 1..254 (16-bit indices)")
    from .bundle.tiles import is_world_folder, read_world

    world = is_world_folder(Path(args.bundle))
    if world and args.terrain3d:
        return _usage("--terrain3d takes a single-terrain bundle; a tiled world exports as one glTF scene only")
    if args.terrain3d:  # both outputs checked before either is written
        from .export.common import check_folder_output
        from .export.godot import WHAT

        check_folder_output(Path(args.terrain3d), WHAT)
    from .progress import StageProgress

    with StageProgress(getattr(args, "quiet", False)) as progress:
        progress("read")
        bundle = read_world(Path(args.bundle)) if world else read_bundle(Path(args.bundle))
        progress("gltf")
        counts = export_gltf(bundle, Path(args.output), GltfSceneOptions(tile_quads=args.tile_quads, terrain_lod=args.terrain_lod,
                                                                         gpu_instancing=not args.no_gpu_instancing))
        if args.terrain3d:
            progress("terrain3d")
            doc = export_terrain3d(bundle, Path(args.terrain3d))
    print(f"wrote {args.output}: " + ", ".join(f"{v} {k}" for k, v in counts.items()))
    if args.terrain3d:
        print(f"wrote {args.terrain3d}: Terrain3D maps {doc['size_px']} px, vertex spacing {doc['vertex_spacing_m']:.4f} m")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every command."""
    p = _Parser(prog="sketch2scene", description="Compile sketches and scene-understanding outputs into Unity-ready bundles.")
    p.add_argument("--version", action="version", version=f"sketch2scene {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    v = sub.add_parser("validate", help="check a bundle: schema, paths, hashes, sizes, splat sums, references; on a tiled world also the grid, every tile and the seams")
    v.add_argument("bundle", help="bundle or world folder")
    v.add_argument("--json", action="store_true", help="machine-readable problems")
    v.set_defaults(func=cmd_validate)

    i = sub.add_parser("info", help="human summary of a bundle or a tiled world (grid, size, per-tile summary)")
    i.add_argument("bundle", help="bundle or world folder")
    i.add_argument("--json", action="store_true", help="machine-readable summary")
    i.set_defaults(func=cmd_info)

    c = sub.add_parser("codes", help="print (or --write) schemas/error-codes.json and the C# ErrorCodes.cs")
    c.add_argument("--write", action="store_true",
                   help="regenerate schemas/error-codes.json and unity_package/Runtime/Core/ErrorCodes.cs in the "
                        "source tree from errors.py: prints a diff, writes only files that changed")
    c.set_defaults(func=cmd_codes)

    e = sub.add_parser("example", help="write a small built-in example bundle")
    e.add_argument("-o", "--output", required=True, help="bundle folder to write (replaced only if it is a bundle)")
    e.add_argument("--resolution", type=int, default=65, help="heightmap resolution, 2^n+1 in 33..4097 (default 65)")
    e.add_argument("--layers", type=int, default=4, help="terrain layers, 1..32 (default 4)")
    e.add_argument("--seed", type=int, default=0, help="random seed of the hills, layers and placements (default 0)")
    _add_heightmap_format(e)
    e.set_defaults(func=cmd_example)

    k = sub.add_parser("compile", help="compile a scene folder into a bundle")
    k.add_argument("scene", help="scene folder (scene.json, image, depth, labels, objects), or a folder of scene folders "
                                 "that tile a world (each placed by its camera; docs/large-worlds.md)")
    k.add_argument("-o", "--output", required=True, help="bundle folder to write (replaced only if it is a bundle)")
    k.add_argument("--heightmap-resolution", type=int, help="2^n+1 in 33..4097 (default: keeps the image's ground sampling)")
    k.add_argument("--alphamap-resolution", type=int, help="power of two (default: heightmap resolution - 1)")
    _add_heightmap_format(k)
    k.add_argument("--water-depth", dest="water_depth_m", type=float, help="lake bed depth below the water level, meters")
    k.add_argument("--textures", help="texture catalog JSON (default: the built-in procedural library)")
    k.add_argument("--categories", help="category map JSON overriding the defaults: {category: {kind, archetype|species|detail}}")
    k.add_argument("--assets", help="asset catalog JSON of .glb files (default: the procedural library only)")
    k.add_argument("--seed", type=int, help="random seed of tree and detail placement (default: the scene's)")
    k.add_argument("--strict", action="store_true", help="fail on bad object instances and on weak estimates (uncertain depth scale, large hidden share) instead of warning")
    k.add_argument("--timings", help="write per-stage timings (seconds) to this JSON file")
    k.add_argument("--quiet", action="store_true", help="print nothing but warnings and errors")
    k.add_argument("--verbose", action="store_true", help="list every warning (by default they are grouped and counted)")
    k.add_argument("--watch", action="store_true", help="rebuild whenever an input file changes (prints what changed and when; Ctrl+C stops)")
    k.add_argument("--serve", action="store_true", help="with --watch: also serve the bundle in the 3D viewer (as `view`), live-reloading")
    _add_tiles_options(k, "compile the scene as one terrain (it must fit in memory), then cut it into NxN tiles")
    k.set_defaults(func=cmd_compile)

    sk = sub.add_parser("sketch", help="build a bundle from a sketch (PNG in the paper's colors, or one-hot .npy)")
    sk.add_argument("sketch", help="PNG (colors per --legend; white, black or transparent = blank) or one-hot .npy (C, H, W)")
    sk.add_argument("-o", "--output", required=True, help="bundle folder to write (replaced only if it is a bundle)")
    sk.add_argument("--style", action=_StyleAction, metavar="NAME",
                    help="landscape style preset (`--style list` or `sketch2scene styles` lists them; "
                         "default: the one --prompt's words name, else temperate)")
    sk.add_argument("--relief", default="normal",
                    help="relief: flat, gentle, normal (default), hilly, mountainous, or a multiplier in 0..5 of the "
                         "style's relief, which grows with --size-m")
    sk.add_argument("--prompt", help="text prompt; without --style, picks the preset whose name or prompt word it holds")
    sk.add_argument("--seed", type=int, default=0, help="random seed of the world built from the sketch (default 0)")
    sk.add_argument("--view", choices=["iso", "top"], default="iso", help="iso: drawn in the isometric view (default); top: a map, north up")
    sk.add_argument("--legend", help="legend JSON (sketch2scene.legend/1) for other colors or categories")
    sk.add_argument("--channels", help="category list JSON of a one-hot .npy (default: NAME.json beside it)")
    sk.add_argument("--deskew", action="store_true", help="a photo of paper: map the page's quadrilateral to a rectangle first")
    sk.add_argument("--size-m", type=float, default=200.0, help="terrain side in meters")
    sk.add_argument("--azimuth", type=float, default=45.0, help="iso view azimuth, degrees")
    sk.add_argument("--elevation", type=float, default=35.264, help="iso view elevation, degrees")
    sk.add_argument("--render-px", type=int, help="width of the concept image the compiler reads (default: 768 per 200 m of terrain)")
    sk.add_argument("--via-image", action="store_true",
                    help="the paper's route: compile the rendered concept image (depth, labels, masks) instead of the built world")
    sk.add_argument("--keep-scene", help="also write the built world's scene folder (format v1) here")
    sk.add_argument("--heightmap-resolution", type=int, help="2^n+1 in 33..4097")
    sk.add_argument("--alphamap-resolution", type=int, help="power of two")
    _add_heightmap_format(sk)
    sk.add_argument("--textures", help="texture catalog JSON")
    sk.add_argument("--categories", help="category map JSON")
    sk.add_argument("--assets", help="asset catalog JSON of .glb files")
    sk.add_argument("--strict", action="store_true", help="fail on bad object instances and weak estimates instead of warning")
    sk.add_argument("--timings", help="write per-stage timings (seconds) to this JSON file")
    sk.add_argument("--quiet", action="store_true", help="print nothing but warnings and errors")
    sk.add_argument("--verbose", action="store_true", help="list every warning (by default they are grouped and counted)")
    sk.add_argument("--watch", action="store_true", help="rebuild whenever an input file changes (prints what changed and when; Ctrl+C stops)")
    sk.add_argument("--serve", action="store_true", help="with --watch: also serve the bundle in the 3D viewer (as `view`), live-reloading")
    _add_tiles_options(sk, "a world of N tiles east by M north, compiled tile by tile on Dask (bundle format 1.1)")
    sk.set_defaults(func=cmd_sketch)

    b = sub.add_parser("batch", help="compile many scene folders and sketches, one Dask task and one bundle each")
    b.add_argument("inputs", nargs="+", metavar="SCENE", help="scene folders and sketch files (.png, .jpg, .npy)")
    b.add_argument("-o", "--output", required=True, help="folder of the bundles: OUT/<scene folder name or sketch name>")
    b.add_argument("--seed", type=int, help="random seed (default: each scene's; sketches: 0)")
    b.add_argument("--size-m", type=float, default=200.0, help="terrain side of the sketches, meters (default 200)")
    b.add_argument("--view", choices=["iso", "top"], default="iso", help="how the sketches are drawn: iso (default) or top (a map)")
    _add_dask_options(b)
    b.add_argument("--resume", action="store_true", help="keep the bundles already in OUT (a batch that was interrupted goes on)")
    b.add_argument("--quiet", action="store_true", help="print nothing but warnings and errors")
    b.set_defaults(func=cmd_batch)

    st = sub.add_parser("styles", help="list the style presets of `sketch --style` (one line each)")
    st.set_defaults(func=cmd_styles)

    se = sub.add_parser("sketch-encode", help="write a sketch PNG as the paper's N-channel one-hot .npy (+ category list)")
    se.add_argument("sketch", help="sketch PNG in the legend's colors")
    se.add_argument("-o", "--output", required=True, help="NAME.npy; NAME.json gets the channel order")
    se.add_argument("--legend", help="legend JSON (sketch2scene.legend/1; default: the paper's colors)")
    se.add_argument("--deskew", action="store_true", help="a photo of paper: map the page's quadrilateral to a rectangle first")
    se.set_defaults(func=cmd_sketch_encode)

    y = sub.add_parser("synth", help="render a random synthetic scene folder with ground truth")
    y.add_argument("-o", "--output", required=True, help="scene folder to write")
    y.add_argument("--seed", type=int, default=0, help="random seed of the world (default 0)")
    y.add_argument("--size", type=int, default=512, help="image width in pixels")
    y.add_argument("--elevation", type=float, default=35.264, help="camera elevation, degrees (default: isometric)")
    y.add_argument("--azimuth", type=float, default=45.0, help="camera azimuth, degrees (default 45)")
    y.add_argument("--rugged", action="store_true",
                   help="rugged ground (eroded ridges, fault scarps, steep slopes to the edges, 400 m, 90 m relief) "
                        "instead of the gentle 200 m valley")
    y.add_argument("--water", choices=["sea", "lake", "none"], default="sea", help="with --rugged: a sea coast, a lake or no water")
    y.add_argument("--depth-kind", choices=["metric", "affine", "disparity", "noisy_affine", "noisy_disparity"], default="metric",
                   help="metric depth; affine (true = a * stored + b); disparity (inverse depth up to scale and shift, "
                        "as Depth-Anything gives); noisy_affine (affine with edge smoothing, a low-frequency warp and "
                        "noise, written as kind affine); noisy_disparity (the same errors made on the disparity, written "
                        "as kind disparity). Truth parameters in ground_truth/truth.json")
    y.add_argument("--depth-format", choices=["exr", "npy", "png16"], default="exr", help="file format of the depth map (default exr)")
    y.add_argument("--buildings", type=int, default=8, help="number of buildings (default 8)")
    y.add_argument("--trees", type=int, default=40, help="number of trees (default 40)")
    y.add_argument("--axis-aligned", action="store_true", help="no rotated buildings")
    y.set_defaults(func=cmd_synth)

    u = sub.add_parser("export-usd", help="export a bundle, or a tiled world (one stage, one prim per tile), as OpenUSD (.usda, .usdc or .usdz)")
    u.add_argument("bundle", help="bundle or world folder")
    u.add_argument("-o", "--output", required=True, help="USD file to write: .usda, .usdc or .usdz")
    u.add_argument("--up-axis", choices=["y", "z"], default="y", help="z for Omniverse and Unreal (the scene is rotated)")
    u.add_argument("--terrain-lod", type=int, default=0, help="keep every 2^N-th heightmap sample")
    u.add_argument("--tile-quads", type=int, default=256, help="terrain tile size in quads")
    u.add_argument("--texel-m", type=float, default=0.25, help="texel size of the baked terrain albedo, meters")
    u.add_argument("--check", action="store_true", help="run usd-core's validators on the result")
    u.set_defaults(func=cmd_export_usd)

    ue = sub.add_parser("export-unreal", help="export a bundle for Unreal's Landscape import (16-bit PNG/RAW, weight maps, actors script)")
    ue.add_argument("bundle", help="bundle folder")
    ue.add_argument("-o", "--output", required=True, help="folder to write (replaced only if it is an earlier export)")
    ue.add_argument("--size", type=int, help="Landscape size: 505, 1009, 2017, 4033 or 8129 (default: nearest the bundle's)")
    ue.set_defaults(func=cmd_export_unreal)

    gl = sub.add_parser("export-gltf", help="export a bundle or a tiled world as one glTF 2.0 scene (.glb: Godot 4, Blender, three.js)")
    gl.add_argument("bundle", help="bundle or world folder")
    gl.add_argument("-o", "--output", required=True, help="the .glb to write")
    gl.add_argument("--tile-quads", type=int, default=128, help="terrain tile size in quads (<= 254)")
    gl.add_argument("--terrain-lod", type=int, default=0, help="keep every 2^N-th heightmap sample")
    gl.add_argument("--no-gpu-instancing", action="store_true",
                    help="one node per tree instead of EXT_mesh_gpu_instancing (for readers without it, e.g. Godot 4)")
    gl.add_argument("--terrain3d", metavar="DIR", help="also write Godot Terrain3D maps (EXR height, control, color) to DIR")
    gl.set_defaults(func=cmd_export_gltf)

    un = sub.add_parser("understand", help="an isometric image -> a scene folder (depth, instances, labels, basemap) with local models")
    un.add_argument("image", help="isometric concept image (PNG or JPEG)")
    un.add_argument("-o", "--output", required=True, help="scene folder to write (must not exist, or be empty)")
    un.add_argument("--elevation", type=float, default=35.264, help="camera elevation above the ground, degrees (default: isometric)")
    un.add_argument("--azimuth", type=float, default=45.0, help="camera azimuth, degrees (default 45)")
    un.add_argument("--pixel-size", type=float, default=0.4, help="ground meters per pixel across the view")
    un.add_argument("--depth-model", required=True, metavar="FOLDER",
                    help="required: local folder of a depth model saved with save_pretrained (config.json, "
                         "model.safetensors, preprocessor_config.json), e.g. a copy of "
                         "depth-anything/Depth-Anything-V2-Small-hf; nothing is downloaded")
    un.add_argument("--detector", help="local folder of an open-vocabulary detector (e.g. OWLv2)")
    un.add_argument("--segmenter", help="local folder of SAM (SamModel), prompted with the detector's boxes")
    un.add_argument("--categories", help="comma-separated detector queries (default: building, house, tree, bridge, rock, boat)")
    un.add_argument("--threshold", type=float, default=0.15, help="detector score threshold")
    un.add_argument("--inpainter", help="local folder of a diffusers inpainting pipeline for the basemap (default: OpenCV inpainting)")
    un.add_argument("--inpaint-steps", type=int, default=30, help="denoising steps of --inpainter (default 30)")
    un.add_argument("--seed", type=int, default=0, help="random seed of the inpainter (default 0)")
    un.add_argument("--device", choices=["cpu", "cuda"], default="cpu", help="where the models run (default cpu)")
    un.add_argument("--quiet", action="store_true", help="print nothing but warnings and errors")
    un.set_defaults(func=cmd_understand)

    vw = sub.add_parser("view", help="show a bundle in 3D in the browser (served on localhost), or --screenshot it headless")
    vw.add_argument("bundle", help="bundle folder")
    vw.add_argument("--port", type=int, default=8025, help="local port to serve on (default 8025; 0: any free port)")
    vw.add_argument("--open", action="store_true", help="also open the page in the default browser")
    vw.add_argument("--screenshot", metavar="PNG", help="render one picture with headless Chromium into this PNG and exit")
    vw.add_argument("--size", type=int, nargs=2, default=[1280, 800], metavar=("W", "H"), help="with --screenshot: window size in pixels (default 1280 800)")
    vw.add_argument("--hide", nargs="+", choices=["terrain", "splat", "water", "prefabs", "trees"],
                    help="with --screenshot: layers to switch off first")
    vw.set_defaults(func=cmd_view)

    d = sub.add_parser("demo", help="the example sketch and a synthetic scene: build, validate, export USD, previews")
    d.add_argument("-o", "--output", default="build/demo", help="folder for the demo's bundles and USD files")
    d.add_argument("--sketch", help="another sketch PNG instead of examples/sketches/river-village.png")
    d.add_argument("--size", type=int, default=768, help="width of the synthetic concept image, pixels (default 768)")
    d.add_argument("--seed", type=int, default=0, help="random seed of both builds (default 0)")
    d.set_defaults(func=cmd_demo)
    return p


# Numeric options' ranges, checked after parsing (every float option is also checked
# for NaN/inf): (command, dest) -> (low, high), both inclusive. Values outside would
# overflow, allocate without bound or loop for hours downstream.
OPTION_RANGES: dict[tuple[str, str], tuple[float, float]] = {
    ("compile", "water_depth_m"): (0.0, 1000.0), ("sketch", "water_depth_m"): (0.0, 1000.0),
    ("sketch", "azimuth"): (-360.0, 360.0), ("synth", "azimuth"): (-360.0, 360.0),
    ("understand", "azimuth"): (-360.0, 360.0), ("synth", "size"): (64, 4096), ("demo", "size"): (64, 4096),
    ("synth", "buildings"): (0, 1000), ("synth", "trees"): (0, 100_000),
    ("export-usd", "terrain_lod"): (0, 12), ("export-usd", "tile_quads"): (8, 4096),
    ("export-usd", "texel_m"): (1e-3, 1e4), ("understand", "threshold"): (0.0, 1.0),
    ("understand", "inpaint_steps"): (1, 1000),
}


def _check_numbers(args) -> int | None:
    """Usage exit (2) with S2S-E912 for a NaN/inf float option or one out of its range."""
    import math

    command = getattr(args, "command", None)
    for dest, value in sorted(vars(args).items()):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            continue
        flag = "--" + dest.replace("_", "-")
        if isinstance(value, float) and not math.isfinite(value):
            print(f"S2S-E912 OptionNotFinite: {flag} must be a finite number, got {value}", file=sys.stderr)
            return 2
        lo_hi = OPTION_RANGES.get((command, dest))
        if lo_hi and not lo_hi[0] <= value <= lo_hi[1]:
            print(f"S2S-E912 OptionNotFinite: {flag} must be in {lo_hi[0]}..{lo_hi[1]}, got {value}", file=sys.stderr)
            return 2
    return None


def _environment_problem(exc: BaseException) -> Problem | None:
    """The one error path for the environment: OSError (disk full, read-only, permission,
    folder vs file, name too long, link loop), a NUL byte in a path, out of memory."""
    from .errors import os_problem

    if isinstance(exc, (OSError, MemoryError)):
        return os_problem(exc)
    if isinstance(exc, ValueError) and "null" in str(exc) and ("byte" in str(exc) or "character" in str(exc)):
        return os_problem(exc)
    if isinstance(exc, RecursionError):
        return Problem("S2S-E018", "input nested too deeply to process (folders or documents); flatten it")
    return None


def main(argv: Sequence[str] | None = None) -> int:
    """Parse argv, run the command; the exit code (0 ok, 1 invalid input, 2 usage)."""
    args = build_parser().parse_args(argv)
    bad = _check_numbers(args)
    if bad is not None:
        return bad
    try:
        return int(args.func(args) or 0)
    except S2SError as exc:
        _print_problems(exc.problems, getattr(args, "json", False), out=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("interrupted; nothing was written", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader of our output went away (`... | head`): stop quietly, as Unix tools do.
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except (OSError, ValueError, MemoryError, RecursionError) as exc:
        problem = _environment_problem(exc)
        if problem is None:
            raise
        _print_problems([problem], getattr(args, "json", False), out=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
