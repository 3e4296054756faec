"""Tiles and batch items as Dask tasks.

A build connects to a scheduler (`--scheduler tcp://HOST:8786`) or starts a
`dask.distributed.LocalCluster` of worker processes (one thread each), submits one
task per missing tile and publishes the world when every tile is in. Each task
writes its tile itself (`bundle.tiles.write_tile`: a temporary folder renamed into
place, tile.json last), so the build folder must be reachable at the same path from
every worker (a shared file system on a real cluster). A task that raises is
retried (`TASK_RETRIES`); a worker that dies mid-task loses only its temporary
folder, and the scheduler reruns the task elsewhere. Nothing about the cluster
(worker count, timings, which tiles were reused) goes into the world: the same
inputs give the same bytes however the tiles were scheduled.
"""
from __future__ import annotations

import logging
import os
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Callable, Iterable

from ..errors import Problem, S2SError, fail

TASK_RETRIES = 3  # a tile task that raises is tried this many more times before the build fails
CONNECT_TIMEOUT_S = 20


def _dask():
    try:
        import dask  # noqa: F401
        import distributed
    except ImportError as e:  # pragma: no cover - a dependency of the package
        raise fail("S2S-E163", f"dask/distributed could not be imported ({e}); pip install dask distributed") from e
    return distributed


def default_workers() -> int:
    """The machine's cores (the CPUs this process may run on)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


@dataclass
class Cluster:
    """A connected client and, for a local cluster, the cluster it started."""

    client: Any
    cluster: Any = None
    dashboard: str | None = None

    @property
    def address(self) -> str:
        """The scheduler's address (tcp://host:port)."""
        return self.client.scheduler.address

    def n_workers(self) -> int:
        """Workers connected to the scheduler now."""
        return len(self.client.scheduler_info(n_workers=-1).get("workers", {}))

    def close(self) -> None:
        """Close the client, and the local cluster when this started one."""
        try:
            self.client.close()
        finally:
            if self.cluster is not None:
                self.cluster.close()


def connect(workers: int | None = None, scheduler: str | None = None) -> Cluster:
    """A client of `scheduler`, or of a new LocalCluster of `workers` processes
    (default: the machine's cores). Dask's dashboard runs only where bokeh is
    installed (it is not a dependency)."""
    distributed = _dask()
    if scheduler:
        try:
            client = distributed.Client(scheduler, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError) as e:
            raise fail("S2S-E162", f"no Dask scheduler answered at {scheduler} ({e})", actual=scheduler) from e
        return Cluster(client, None, _dashboard(client))
    n = default_workers() if workers is None else int(workers)
    if n < 1:
        raise fail("S2S-E901", "--workers must be at least 1", actual=n)
    try:
        import bokeh  # noqa: F401

        has_dashboard = True
    except ImportError:
        has_dashboard = False
    # The scheduler serves HTTP (the dashboard, or its health routes without bokeh)
    # whatever is asked; a free port chosen by the OS keeps a second build from
    # colliding with a first on 8787 and warning about it.
    cluster = distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True, memory_limit=0,
                                       dashboard_address=":0", silence_logs=logging.ERROR)
    client = distributed.Client(cluster)
    return Cluster(client, cluster, _dashboard(client) if has_dashboard else None)


def _dashboard(client) -> str | None:
    try:
        return client.dashboard_link
    except Exception:  # noqa: BLE001 - no dashboard is not an error
        return None


@dataclass
class TileRun:
    """What a build did (for the console and --timings, never for the world)."""

    computed: list[tuple[int, int]] = field(default_factory=list)
    reused: list[tuple[int, int]] = field(default_factory=list)
    tile_s: dict[str, float] = field(default_factory=dict)  # "i_j" -> seconds in its task
    workers: int = 0
    scheduler: str | None = None
    dashboard: str | None = None
    warnings: list[Problem] = field(default_factory=list)
    timings_s: dict[str, float] = field(default_factory=dict)


def sketch_tile_task(source, spec, build_dir: str, index: tuple[int, int]):
    """One Dask task: compile tile `index` of a sketch world and write it."""
    from ..bundle.tiles import write_tile
    from .sketch import compile_tile

    t0 = time.perf_counter()
    tile, warnings = compile_tile(source, index)
    record = write_tile(Path(build_dir), spec, tile)
    del tile
    release_memory()
    return tuple(index), record, [w.as_dict() for w in warnings], time.perf_counter() - t0


def data_tile_task(tile, spec, build_dir: str, index: tuple[int, int]):
    """One Dask task: write a tile whose arrays are already made (a split bundle)."""
    from ..bundle.tiles import write_tile

    t0 = time.perf_counter()
    record = write_tile(Path(build_dir), spec, tile)
    return tuple(index), record, [], time.perf_counter() - t0


INPUTS_MARK = ".s2s-inputs"  # in the build folder: what its tiles were compiled from (for --resume)


def inputs_digest(spec, data, per_tile: dict | None = None) -> str:
    """sha256 of everything a world's tiles are a function of: the tile layout of the
    spec and the task's inputs (the coarse layout and plan, or each tile's arrays).
    --resume reuses tiles only of a build with the same digest."""
    import hashlib

    import numpy as np

    h = hashlib.sha256(repr(tile_spec(spec)).encode())

    def add(obj) -> None:
        if isinstance(obj, np.ndarray):
            h.update(f"{obj.dtype}{obj.shape}".encode())
            h.update(np.ascontiguousarray(obj).tobytes())
        elif hasattr(obj, "__dataclass_fields__"):
            h.update(type(obj).__name__.encode())
            for name in obj.__dataclass_fields__:
                h.update(name.encode())
                add(getattr(obj, name))
        elif isinstance(obj, dict):
            for k in sorted(obj, key=repr):
                h.update(repr(k).encode())
                add(obj[k])
        elif isinstance(obj, (list, tuple)):
            h.update(b"[")
            for v in obj:
                add(v)
            h.update(b"]")
        else:
            h.update(repr(obj).encode())

    add(data)
    add(per_tile)
    return h.hexdigest()


def release_memory() -> None:
    """Collect garbage and give freed heap pages back to the OS (glibc keeps them
    otherwise: a finished plan or tile would stay in the process's RSS)."""
    import ctypes
    import gc

    gc.collect()
    try:
        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):  # not glibc
        pass


def warm_worker() -> None:
    """Imports a tile task needs, done once per worker before the tiles (so a
    tile's seconds are its work, not the interpreter's start)."""
    from ..bundle import tiles  # noqa: F401
    from . import sketch  # noqa: F401


def _identity(x):
    return x


def tile_spec(spec):
    """The part of a world's spec that write_tile reads (no shared blobs, no
    placements): what every task is sent."""
    return replace(spec, blobs={}, trees=[], prefabs=[], water=[], assets=[], report={})


def run_tiles(cluster: Cluster, build: Path, spec, todo: Iterable[tuple[int, int]], task: Callable, data,
              progress: Callable[[str], None] | None = None, per_tile: dict | None = None,
              label: str = "tile") -> tuple[dict, TileRun]:
    """Submit task(data, spec, build, index) for every index in `todo` (data: one
    object every task reads, or with `per_tile` each tile's own; spec: the world's,
    or None for tasks that do not write tiles) and gather the records as they
    finish. Returns (records by index, the run). `label` names the tasks (their
    keys and progress lines)."""
    distributed = _dask()
    say = progress or (lambda line: None)
    client = cluster.client
    todo = list(todo)
    run = TileRun(workers=cluster.n_workers(), scheduler=cluster.address, dashboard=cluster.dashboard)
    # Shared inputs as tasks of their own, not scattered data: the scheduler keeps
    # their definition, so a worker that dies with the only copy costs a recompute.
    spec_f = client.submit(_identity, tile_spec(spec), pure=False) if spec is not None else None
    data_f = client.submit(_identity, data, pure=False) if per_tile is None else None
    futures = {}
    for index in todo:
        arg = data_f if per_tile is None else per_tile[index]
        fut = client.submit(task, arg, spec_f, str(build), index, retries=TASK_RETRIES, pure=False,
                            key=f"{label}-{index[0]}_{index[1]}-{os.getpid()}-{id(build)}")
        futures[fut] = index
    records: dict = {}
    total = len(todo)
    t0 = time.perf_counter()
    try:
        for n, fut in enumerate(distributed.as_completed(futures), start=1):
            index = futures[fut]
            try:
                got, record, warnings, seconds = fut.result()
            except S2SError:
                raise
            except Exception as e:  # noqa: BLE001 - reported with the tile's index
                raise fail("S2S-E161", f"{label} {list(index)} failed after {TASK_RETRIES} retries: {type(e).__name__}: {e}",
                           actual=list(index)) from e
            records[tuple(got)] = record
            run.computed.append(tuple(got))
            run.tile_s[f"{got[0]}_{got[1]}"] = round(seconds, 3)
            run.warnings += [Problem(**w) for w in warnings]
            say(f"  {label} {n}/{total} {got[0]}_{got[1]} done in {seconds:.1f} s ({time.perf_counter() - t0:.1f} s elapsed)")
    finally:
        for fut in futures:
            fut.cancel()
        for fut in (spec_f, data_f):
            if fut is not None:
                fut.cancel()
    run.computed.sort(key=lambda ix: (ix[1], ix[0]))
    return records, run


def build_world(target: Path, spec, task: Callable, data, *, workers: int | None = None, scheduler: str | None = None,
                resume: bool = False, progress: Callable[[str], None] | None = None, per_tile: dict | None = None,
                cluster: Cluster | None = None) -> TileRun:
    """Compile the missing tiles of the world headed for `target` on Dask and publish
    it (bundle.tiles: build folder beside the target, manifest last, swapped in).
    With `resume`, the build folder's complete tiles are kept and not recomputed."""
    from ..bundle.tiles import completed_tiles, open_build, write_world

    say = progress or (lambda line: None)
    target = Path(target)
    t0 = time.perf_counter()
    build = open_build(target, resume=resume)
    digest = inputs_digest(spec, data, per_tile)
    mark = build / INPUTS_MARK
    if resume and (not mark.is_file() or mark.read_text().strip() != digest):
        say("the interrupted build was of other inputs (sketch, options, grid): its tiles are not reused")
        build = open_build(target, resume=False)
    mark.write_text(digest + "\n")  # removed at publish (write_world keeps only the world's files)
    done = completed_tiles(build, tile_spec(spec)) if resume else {}
    todo = [ix for ix in spec.indices() if ix not in done]
    n, m = spec.tile_count
    say(f"world {n}x{m} tiles of {spec.heightmap_resolution}^2 -> {target}: {len(todo)} to compile"
        + (f", {len(done)} complete from the interrupted build" if done else ""))
    records = dict(done)
    run = TileRun(reused=sorted(done, key=lambda ix: (ix[1], ix[0])))
    if todo:
        own = cluster is None
        t1 = time.perf_counter()
        c = connect(workers, scheduler) if own else cluster
        try:
            c.client.run(warm_worker)
            run.timings_s["cluster"] = time.perf_counter() - t1
            say(f"  dask: {c.n_workers()} worker(s) at {c.address}"
                + (f"; dashboard {c.dashboard}" if c.dashboard else "; no dashboard (bokeh is not installed)"))
            got, ran = run_tiles(c, build, spec, todo, task, data, say, per_tile)
        finally:
            if own:
                c.close()
        records.update(got)
        ran.reused, ran.timings_s = run.reused, run.timings_s
        run = ran
    run.timings_s["tiles"] = time.perf_counter() - t0 - run.timings_s.get("cluster", 0.0)
    t1 = time.perf_counter()
    write_world(build, spec, records, target=target)
    run.timings_s["publish"] = time.perf_counter() - t1
    say(f"wrote {target}: {len(run.computed)} tile(s) compiled, {len(run.reused)} reused")
    return run
