"""`sketch2scene validate`: every problem of a bundle, each with its code and location."""
from __future__ import annotations

from pathlib import Path

from ..errors import Problem
from .rules import DOCUMENT_RULES, BundleContext, ManifestRule


def check_bundle(root: Path) -> BundleContext:
    """Run every rule on the bundle folder `root`; the context holds problems and data."""
    ctx = BundleContext(Path(root))
    if not ctx.root.is_dir():
        ctx.add(Problem("S2S-E001", "bundle folder does not exist", file=str(root)))
        return ctx
    ManifestRule().check(ctx)
    if ctx.manifest is None:
        return ctx
    for rule in DOCUMENT_RULES:
        rule.check(ctx)
    return ctx


def validate_bundle(root: Path) -> list[Problem]:
    return check_bundle(root).problems
