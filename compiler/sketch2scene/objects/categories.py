"""The category map: what each instance category becomes (defaults in defaults.py)."""
from __future__ import annotations

from pathlib import Path

from .. import jsonio
from ..assets.procedural import TREE_SPECIES
from ..defaults import DETAIL_RULES
from ..errors import fail

KINDS = {"prefab": "archetype", "tree": "species", "detail": "detail", "skip": None}
ARCHETYPES = ("building", "bridge", "rock", "boat", "fence", "umbrella", "animal", "prop")


def load_category_map(path: Path) -> dict[str, dict[str, str]]:
    """User overrides {category: {"kind": ..., <kind's field>: ...}}
    (schemas/category-map.schema.json); S2S-E115 on errors, naming the file, the
    field's JSON pointer and the value."""
    name = str(path)
    doc = jsonio.read_checked(Path(path), "category-map.schema.json", code="S2S-E115", what="category map")
    allowed = {"archetype": ARCHETYPES, "species": TREE_SPECIES, "detail": tuple(r.name for r in DETAIL_RULES)}
    out = {}
    for cat, rule in doc.items():
        ptr = "/" + cat.replace("~", "~0").replace("/", "~1")
        field = KINDS[rule["kind"]]
        if field is not None and rule.get(field) not in allowed[field]:
            raise fail("S2S-E115", f"unknown {field}", file=name, pointer=f"{ptr}/{field}", actual=rule.get(field),
                       expected=list(allowed[field]))
        out[cat.lower()] = {k: str(v) for k, v in rule.items()}
    return out
