"""`sketch2scene validate`: every problem of a bundle, each with its code and location."""
from __future__ import annotations

import errno
import os
from collections.abc import Mapping
from pathlib import Path

from ...errors import Problem
from .rules import DOCUMENT_RULES, BundleContext, ManifestRule


MAX_RETRIES = 5


def check_bundle(root: Path, *, trusted_tiles: Mapping[tuple[int, int], dict] | None = None) -> BundleContext:
    """Run every rule on the bundle folder `root`; the context holds problems and data.

    `trusted_tiles` (a world's publish only): tile records whose files the builder
    has just checked against their fingerprint (bundle.tiles._check_tiles). A tile
    file listed with the record's size and hash is then only stat'ed, not hashed,
    and the tile's seams and detail maxima come from the record's `edges`; every
    other rule runs as for any reader.

    A writer swaps a new bundle in with one atomic exchange of the folder, so a reader
    that started on the old folder may read later files from the new one. The folder
    is held open (its inode cannot be reused) and compared with the path after the
    rules ran: if the path now names another folder, the read saw a rewrite and is
    repeated, so the result always describes one build."""
    root = Path(root)
    for _ in range(MAX_RETRIES):
        try:
            fd = os.open(root, os.O_RDONLY | os.O_DIRECTORY)
        except OSError as exc:
            ctx = BundleContext(root)
            what = "does not exist" if exc.errno == errno.ENOENT else f"cannot be opened: {exc.strerror or exc}"
            ctx.add(Problem("S2S-E001", f"bundle folder {what}", file=str(root)))
            return ctx
        try:
            before = os.fstat(fd)
            ctx = _check_once(root, trusted_tiles)
            try:
                after = os.stat(root)
            except OSError:
                after = None
        finally:
            os.close(fd)
        if after is not None and (after.st_dev, after.st_ino) == (before.st_dev, before.st_ino):
            return ctx
    ctx = BundleContext(root)
    ctx.add(Problem("S2S-E019", f"the bundle was rewritten during each of {MAX_RETRIES} reads; try again", file=str(root)))
    return ctx


def _check_once(root: Path, trusted_tiles=None) -> BundleContext:
    ctx = BundleContext(root)
    ctx.trust_tiles(trusted_tiles or {})
    ManifestRule().check(ctx)
    if ctx.manifest is None:
        return ctx
    for rule in DOCUMENT_RULES:
        rule.check(ctx)
    return ctx


def validate_bundle(root: Path) -> list[Problem]:
    """Every problem of the bundle (or tiled world) folder `root`, errors and
    warnings, each with its stable code, file and location; [] when it is valid."""
    return check_bundle(root).problems
