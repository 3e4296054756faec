"""docs/bundle-format.md must keep up with the schemas and the error codes."""
import json
import re
from pathlib import Path

from sketch2scene.errors import CODES
from sketch2scene.jsonio import schemas_dir

DOC = (Path(__file__).parents[1] / "docs" / "bundle-format.md").read_text("utf-8")


def test_every_bundle_code_is_documented():
    for code, (name, _) in CODES.items():
        if code.startswith("S2S-E0"):
            assert re.search(rf"\| {code} \| {name} \|", DOC), code


def test_every_manifest_field_is_documented():
    schema = json.loads((schemas_dir() / "bundle.schema.json").read_text())
    for key in schema["properties"]:
        assert f"`{key}" in DOC, key
    for key in schema["properties"]["terrain"]["properties"]:
        assert f"`terrain.{key}`" in DOC, key
    placements = json.loads((schemas_dir() / "placements.schema.json").read_text())
    for key in placements["properties"]["prefabs"]["items"]["properties"]:
        assert f'"{key}"' in DOC, key


def test_sketch_doc_matches_the_default_legend_and_codes():
    from sketch2scene.defaults import SKETCH_DEFAULT_LEGEND

    doc = (Path(__file__).parents[1] / "docs" / "sketch.md").read_text("utf-8")
    for name, rgb in SKETCH_DEFAULT_LEGEND.items():
        assert re.search(rf"\| {name} \| \w+ \| `#{'%02x%02x%02x' % rgb}` \|", doc), name
    for code in CODES:
        if code.startswith(("S2S-E12", "S2S-W12")):
            assert code in doc, code


def test_sketch_doc_lists_every_style_preset_and_relief_level():
    from sketch2scene.defaults import RELIEF_LEVELS, STYLE_PRESETS

    doc = (Path(__file__).parents[1] / "docs" / "sketch.md").read_text("utf-8")
    for preset in STYLE_PRESETS:
        assert re.search(rf"\| {preset.name}( \(default\))? \| [^|]+ \| {preset.relief_m:g} m \|", doc), preset.name
    for name, mult in RELIEF_LEVELS.items():
        assert f"`{name}` ({mult:g}x" in doc, name
    for code in ("S2S-E180", "S2S-E181"):
        assert code in doc, code


def _readme_layout() -> str:
    """The README's "What is here" item on compiler/sketch2scene/."""
    readme = (Path(__file__).parents[1] / "README.md").read_text("utf-8")
    section = readme.split("## What is here", 1)[1].split("\n## ", 1)[0]
    return section.split("- `schemas/`", 1)[0]


def test_readme_layout_names_every_package_and_module():
    """Each package folder and top-level module of compiler/sketch2scene/ is named
    in the README's layout (`name/` or `name.py`), and each name there exists."""
    src = Path(__file__).parents[1] / "compiler" / "sketch2scene"
    layout = _readme_layout()
    expected = {f"{p.name}/" for p in src.iterdir() if (p / "__init__.py").is_file()}
    expected |= {p.name for p in src.glob("*.py") if p.name != "__init__.py"}
    named = set(re.findall(r"`([a-z_]+/|[a-z_]+\.py)`", layout))
    assert expected - named == set()
    # A name the layout gives (`previews/`, `model.py`) is a folder or module somewhere in the package.
    gone = {n for n in named if not any(p.name == n.rstrip("/") and p.is_dir() == n.endswith("/") for p in src.rglob("*"))}
    assert gone == set()


def test_every_public_function_and_class_has_a_docstring():
    """Module-level functions and classes not named with a leading underscore, and
    their public methods and properties (dunder methods aside); a method that
    overrides a documented one of a base class in its module has that one's."""
    import ast

    src = Path(__file__).parents[1] / "compiler" / "sketch2scene"
    missing = []
    for path in sorted(src.rglob("*.py")):
        body = ast.parse(path.read_text("utf-8")).body
        documented = {n.name: {m.name for m in n.body if isinstance(m, ast.FunctionDef) and ast.get_docstring(m)}
                      for n in body if isinstance(n, ast.ClassDef)}
        for node in body:
            if not isinstance(node, (ast.FunctionDef, ast.ClassDef)) or node.name.startswith("_"):
                continue
            if not ast.get_docstring(node):
                missing.append(f"{path.relative_to(src)}:{node.lineno} {node.name}")
            if not isinstance(node, ast.ClassDef):
                continue
            inherited = set().union(*(documented.get(b.id, set()) for b in node.bases if isinstance(b, ast.Name)))
            missing += [f"{path.relative_to(src)}:{m.lineno} {node.name}.{m.name}" for m in node.body
                        if isinstance(m, ast.FunctionDef) and not m.name.startswith("_") and not ast.get_docstring(m)
                        and m.name not in inherited]
    assert missing == [], missing


def test_every_options_field_is_documented():
    """Each field of an options dataclass (defaults.py, the generators' and the
    world's) has a comment on its line or the line above, or is named in the
    class's docstring."""
    import ast

    src = Path(__file__).parents[1] / "compiler" / "sketch2scene"
    undocumented = []
    for rel in ("defaults.py", "synth/world.py", "synth/rugged.py", "synth/monocular.py", "world/model.py"):
        text = (src / rel).read_text("utf-8")
        lines = text.split("\n")
        for node in ast.parse(text).body:
            if not (isinstance(node, ast.ClassDef) and node.name.endswith("Options")):
                continue
            doc = ast.get_docstring(node) or ""
            for item in node.body:
                if isinstance(item, ast.AnnAssign):
                    name = item.target.id
                    own, above = lines[item.lineno - 1], lines[item.lineno - 2].strip()
                    if "#" not in own and not above.startswith("#") and not re.search(rf"\b{name}\b", doc):
                        undocumented.append(f"{rel}: {node.name}.{name}")
    assert undocumented == [], undocumented


def _numpydoc_sections(doc: str) -> dict[str, list[str]]:
    """The sections of a numpydoc docstring ("Parameters", "Returns", ...): each a
    header line underlined with dashes; its lines are those up to the next header."""
    lines = doc.split("\n")
    heads = [i for i in range(len(lines) - 1)
             if lines[i].strip() and re.fullmatch(r"-{3,}", lines[i + 1].strip())
             and len(lines[i + 1].strip()) == len(lines[i].strip())]
    return {lines[i].strip(): lines[i + 2:(heads[k + 1] if k + 1 < len(heads) else len(lines))]
            for k, i in enumerate(heads)}


def _documented_names(section: list[str]) -> list[str]:
    """The names a Parameters section documents: its unindented lines, `a, b : type`
    or `a`, with any leading `*` of *args and **kwargs dropped."""
    names = []
    for line in section:
        if line.strip() and not line[0].isspace():
            names += [n.strip().lstrip("*") for n in line.split(" : ", 1)[0].split(",")]
    return names


def _array_functions():
    """(where, node, is_method) of each public function and public method of a public
    class in compiler/sketch2scene/ whose annotations mention an ndarray."""
    import ast

    src = Path(__file__).parents[1] / "compiler" / "sketch2scene"
    for path in sorted(src.rglob("*.py")):
        body = ast.parse(path.read_text("utf-8")).body
        found = [(n, False) for n in body if isinstance(n, ast.FunctionDef)]
        found += [(m, True) for c in body if isinstance(c, ast.ClassDef) and not c.name.startswith("_")
                  for m in c.body if isinstance(m, ast.FunctionDef)]
        for fn, is_method in found:
            if fn.name.startswith("_"):
                continue
            a = fn.args
            args = a.posonlyargs + a.args + a.kwonlyargs + [x for x in (a.vararg, a.kwarg) if x]
            notes = [ast.unparse(x.annotation) for x in args if x.annotation] + ([ast.unparse(fn.returns)] if fn.returns else [])
            if any(re.search(r"\b(ndarray|NDArray)\b", t) for t in notes):
                yield f"{path.relative_to(src)}:{fn.lineno} {fn.name}", fn, is_method


def _numpydoc_problems(where: str, fn, is_method: bool) -> list[str]:
    """What a function's docstring lacks: numpydoc Parameters (when it takes any)
    and Returns (or Yields, unless it returns None) sections, Parameters naming
    exactly the signature's parameters (self and cls aside), in any order."""
    import ast

    problems = []
    sections = _numpydoc_sections(ast.get_docstring(fn) or "")
    a = fn.args
    params = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs + [x for x in (a.vararg, a.kwarg) if x]]
    if is_method and params and params[0] in ("self", "cls") and not any(
            isinstance(d, ast.Name) and d.id == "staticmethod" for d in fn.decorator_list):
        params = params[1:]
    if params:
        if "Parameters" not in sections:
            problems.append(f"{where}: no Parameters section")
        else:
            named = _documented_names(sections["Parameters"])
            if sorted(named) != sorted(params):
                problems.append(f"{where}: Parameters name {named}, the signature has {params}")
    returns_none = isinstance(fn.returns, ast.Constant) and fn.returns.value is None
    if not returns_none and "Returns" not in sections and "Yields" not in sections:
        problems.append(f"{where}: no Returns section")
    return problems


def test_array_functions_have_numpydoc_parameters_and_returns():
    """Each public function or method that takes or returns an ndarray has numpydoc
    Parameters and Returns sections that match its signature (_numpydoc_problems)."""
    functions = list(_array_functions())
    assert len(functions) > 100  # the scan finds the package's functions
    problems = [p for where, fn, is_method in functions for p in _numpydoc_problems(where, fn, is_method)]
    assert problems == [], "\n".join(problems)


def test_numpydoc_check_reports_missing_sections_and_wrong_names():
    import ast

    src = '''
class C:
    def good(self, xs: np.ndarray, *, k: int = 1) -> np.ndarray:
        """Good.

        Parameters
        ----------
        xs : (N,) float
            Meters.
        k : int

        Returns
        -------
        (N,) float
        """

    def renamed(self, xs: np.ndarray) -> np.ndarray:
        """Renamed.

        Parameters
        ----------
        x : (N,) float

        Returns
        -------
        (N,) float
        """

    def bare(self, xs: np.ndarray) -> np.ndarray:
        """No sections: (N,) float in, (N,) float out."""

    def writes(self, xs: np.ndarray) -> None:
        """Writes.

        Parameters
        ----------
        xs : (N,) float
        """
'''
    methods = {m.name: m for m in ast.parse(src).body[0].body}
    assert _numpydoc_problems("good", methods["good"], True) == []
    assert _numpydoc_problems("writes", methods["writes"], True) == []
    assert _numpydoc_problems("renamed", methods["renamed"], True) == [
        "renamed: Parameters name ['x'], the signature has ['xs']"]
    assert _numpydoc_problems("bare", methods["bare"], True) == ["bare: no Parameters section", "bare: no Returns section"]


def test_numpydoc_parsing_finds_sections_and_names():
    doc = "Summary.\n\nParameters\n----------\nxs, ys : (N,) float\n    Meters.\n*args\n    More.\n\nReturns\n-------\n(N,) bool\n"
    sections = _numpydoc_sections(doc)
    assert set(sections) == {"Parameters", "Returns"}
    assert _documented_names(sections["Parameters"]) == ["xs", "ys", "args"]
    assert _numpydoc_sections("Summary only.\n---\n") == {}
