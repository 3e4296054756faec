"""The package's import graph, read from the source (every import, those inside
functions too): every import names a module that exists, no cycle between the
packages, the export layer reads the bundle model, never the stages that build
it, and the oracle (synth/, with the world/ it renders) shares no code with the
stages it checks."""
import ast
import os
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).parents[1] / "compiler" / "sketch2scene"
# What the exporters may import of the package besides their own modules.
EXPORT_READS = {"assets", "bundle", "errors", "frame", "geometry", "defaults", "jsonio", "progress"}
# What the oracle may import of the package: the world model and renderer, the bundle
# model it scores, the input formats' defaults (the sketch legend's colors).
ORACLE_READS = {"world": set(), "synth": {"world", "bundle", "defaults"}}


def _unit(module: str) -> str:
    """The package a module belongs to ('terrain' for terrain.water), the module
    itself for the top-level ones (cli, pipeline, ...), '__init__' for a name of the
    package's own __init__ (`from . import __version__`)."""
    first = module.split(".")[0]
    return first if (SRC / f"{first}.py").is_file() or (SRC / first).is_dir() else "__init__"


def _imports():
    """(file, line, the importing module's parts, the imported module's parts, whether
    its last part may be a name rather than a module) for every import of the
    package's own modules in its source."""
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC).with_suffix("")
        parts = list(rel.parts)
        is_pkg = parts[-1] == "__init__"
        module_parts = parts[:-1] if is_pkg else parts
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            names = []
            if isinstance(node, ast.ImportFrom) and node.level:
                base = module_parts if is_pkg else module_parts[:-1]
                base = base[: len(base) - (node.level - 1)] if node.level > 1 else base
                mod = [*base, *(node.module.split(".") if node.module else [])]
                names = [(mod, False)] if node.module else [([*mod, a.name], True) for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("sketch2scene"):
                names = [(node.module.split(".")[1:], False)]
            elif isinstance(node, ast.Import):
                names = [(a.name.split(".")[1:], False) for a in node.names if a.name.startswith("sketch2scene.")]
            for mod, may_be_name in names:
                yield path, node.lineno, module_parts, mod, may_be_name


def import_graph() -> dict[str, set[str]]:
    """{package: the packages its modules import}, package-internal imports left out."""
    graph: dict[str, set[str]] = {}
    for _, _, module_parts, mod, _ in _imports():
        here = _unit(".".join(module_parts)) if module_parts else "__init__"
        targets = graph.setdefault(here, set())
        if mod and _unit(".".join(mod)) != here:
            targets.add(_unit(".".join(mod)))
    return graph


def test_every_import_of_the_package_names_a_module_that_exists():
    """Lazy imports inside functions run only on their path: a moved module must
    not leave one behind."""
    missing = []
    def exists(parts):
        return SRC.joinpath(*parts).with_suffix(".py").is_file() or (SRC.joinpath(*parts) / "__init__.py").is_file()

    for path, line, _, mod, may_be_name in _imports():
        if not (exists(mod) or (may_be_name and exists(mod[:-1]))):
            missing.append(f"{path.relative_to(SRC)}:{line} {'.'.join(mod)}")
    assert missing == []


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of the graph as [a, b, ..., a], or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node):
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (found := visit(node)):
            return found
    return None


def test_the_cycle_finder_finds_a_cycle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": set()}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set(), "c": {"a", "b"}}) is None


def test_the_graph_is_read_from_every_kind_of_import():
    graph = import_graph()
    assert "bundle" in graph["export"]  # from ..bundle.model import Bundle
    assert "export" in graph["cli"]  # a lazy import inside a command
    assert "export" in graph["pipeline"]


def test_no_cycle_between_packages():
    assert find_cycle(import_graph()) is None


@pytest.mark.parametrize("layer", ["export"])
def test_exporters_read_only_the_bundle_model(layer):
    assert import_graph()[layer] <= EXPORT_READS, import_graph()[layer] - EXPORT_READS


@pytest.mark.parametrize("layer", sorted(ORACLE_READS))
def test_the_oracle_imports_none_of_the_stages_it_checks(layer):
    assert import_graph().get(layer, set()) <= ORACLE_READS[layer], import_graph()[layer] - ORACLE_READS[layer]


def test_loading_the_oracle_loads_none_of_the_stages():
    """Every module of synth/ and world/ imported in a fresh interpreter: of the
    package only they, the bundle model and defaults are loaded (the package's
    own __init__ loads jit)."""
    names = [f"sketch2scene.{p.parent.name}.{p.stem}" for layer in ORACLE_READS
             for p in sorted((SRC / layer).glob("*.py")) if p.stem != "__init__"]
    code = ("import importlib, sys\n"
            f"for name in {names!r}: importlib.import_module(name)\n"
            "print(' '.join(sorted(m for m in sys.modules if m.startswith('sketch2scene'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={**os.environ, "PYTHONPATH": str(SRC.parent)}).stdout.split()
    allowed = {"sketch2scene", "sketch2scene.jit", "sketch2scene.defaults", "sketch2scene.bundle", "sketch2scene.bundle.model"}
    assert set(names) <= set(out)
    assert {m for m in out if m not in allowed and m.split(".")[1] not in ORACLE_READS} == set()


def test_no_package_imports_another_packages_private_names():
    """A name with a leading underscore is its module's own; another package that
    needs it gets a public, documented one."""
    private = []
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC).with_suffix("")
        parts = [p for p in rel.parts if p != "__init__"]
        here = _unit(".".join(parts)) if parts else "__init__"
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if not (isinstance(node, ast.ImportFrom) and node.level and node.module):
                continue
            base = parts if rel.parts[-1] == "__init__" else parts[:-1]
            base = base[: len(base) - (node.level - 1)] if node.level > 1 else base
            target = _unit(".".join([*base, *node.module.split(".")]))
            for alias in node.names:
                if target != here and alias.name.startswith("_") and not alias.name.startswith("__"):
                    private.append(f"{rel}: {alias.name} from {node.module}")
    assert private == []


def _top_level_names(path: Path) -> set[str]:
    names = set()
    for node in ast.parse(path.read_text(), str(path)).body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names.update((a.asname or a.name).split(".")[0] for a in node.names)
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            for target in (node.targets if isinstance(node, ast.Assign) else [node.target]):
                names.update(n.id for n in ast.walk(target) if isinstance(n, ast.Name))
    return names


def test_every_name_imported_from_a_module_is_defined_there():
    """`from .mod import name` (lazy ones too) names something `mod` defines: a
    moved constant or function must not leave an import of it behind."""
    missing = []
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC).with_suffix("")
        parts = [p for p in rel.parts if p != "__init__"]
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if not (isinstance(node, ast.ImportFrom) and node.level and node.module):
                continue
            base = parts if rel.parts[-1] == "__init__" else parts[:-1]
            base = base[: len(base) - (node.level - 1)] if node.level > 1 else base
            target = SRC.joinpath(*base, *node.module.split("."))
            source = target.with_suffix(".py") if target.with_suffix(".py").is_file() else target / "__init__.py"
            if not source.is_file():
                continue  # reported by the test above
            defined = _top_level_names(source)
            for alias in node.names:
                if alias.name != "*" and alias.name not in defined and not (target / f"{alias.name}.py").is_file() \
                        and not (target / alias.name).is_dir():
                    missing.append(f"{rel}:{node.lineno} {alias.name} from {node.module}")
    assert missing == []
