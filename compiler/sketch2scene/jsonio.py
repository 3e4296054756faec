"""Strict JSON reading shared by the bundle and scene loaders, and schema lookup."""
from __future__ import annotations

import json
import math
import os
import stat
from functools import lru_cache
from pathlib import Path
from typing import Any, Callable

from .errors import Problem, S2SError

MAX_JSON_BYTES = 256 * 1024 * 1024
MAX_JSON_DEPTH = 64


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise ValueError(f"duplicate key {key!r}")
        out[key] = value
    return out


class _NonFinite(ValueError):
    pass


def _reject_constant(name: str) -> Any:
    raise _NonFinite(f"non-finite number {name} is not JSON")


def _finite_float(literal: str) -> float:
    # A literal beyond the double range (1e400) would silently become infinity.
    value = float(literal)
    if not math.isfinite(value):
        raise _NonFinite(f"number {literal[:40]} is beyond the double range")
    return value


def _finite_int(literal: str) -> int:
    # An integer beyond the double range is no coordinate or count, and would overflow
    # every float conversion downstream. (More than 309 digits always is; checked
    # before int() so that Python's 4300-digit limit never decides.)
    value = int(literal) if len(literal.lstrip("-")) <= 309 else None
    try:
        if value is None:
            raise OverflowError
        float(value)
    except OverflowError:
        raise _NonFinite(f"number {literal[:40]}... is beyond the double range") from None
    return value


def _depth(data: bytes) -> int:
    """Maximum bracket nesting, counted outside strings, before json recursion can blow up."""
    depth = best = 0
    in_str = escape = False
    for b in data:
        if in_str:
            if escape:
                escape = False
            elif b == 0x5C:
                escape = True
            elif b == 0x22:
                in_str = False
        elif b == 0x22:
            in_str = True
        elif b in (0x5B, 0x7B):
            depth += 1
            best = max(best, depth)
        elif b in (0x5D, 0x7D):
            depth -= 1
    return best


def parse_json(data: bytes, *, file: str, code: str) -> Any:
    """UTF-8 JSON with no duplicate keys, no NaN/Infinity, bounded size and nesting."""
    if len(data) > MAX_JSON_BYTES:
        raise S2SError(Problem(code, "JSON document too large", file=file, actual=len(data), expected=f"<= {MAX_JSON_BYTES}"))
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise S2SError(Problem(code, f"not UTF-8 at byte {exc.start}", file=file)) from None
    if _depth(data) > MAX_JSON_DEPTH:
        raise S2SError(Problem(code, "JSON nested too deeply", file=file, expected=f"<= {MAX_JSON_DEPTH} levels"))
    try:
        return json.loads(text, object_pairs_hook=_no_duplicates, parse_constant=_reject_constant, parse_float=_finite_float,
                          parse_int=_finite_int)
    except json.JSONDecodeError as exc:
        raise S2SError(Problem(code, f"invalid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}", file=file)) from None
    except _NonFinite as exc:
        raise S2SError(Problem("S2S-E051", str(exc), file=file)) from None
    except ValueError as exc:
        raise S2SError(Problem(code, str(exc), file=file)) from None


_KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


def special_file_kind(mode: int) -> str | None:
    """None for a regular file, else what it is ("a FIFO", "a folder", ...)."""
    if stat.S_ISREG(mode):
        return None
    return next((name for test, name in _KINDS if test(mode)), "not a regular file")


def ensure_regular(path: Path, *, what: str, limit: int | None = None, too_large_code: str = "S2S-E050") -> os.stat_result:
    """stat `path` (following links) and refuse anything but a regular file of at most
    `limit` bytes, before it is opened: a FIFO would block, /dev/zero never ends."""
    st = os.stat(path)
    kind = special_file_kind(st.st_mode)
    if kind:
        raise S2SError(Problem("S2S-E017", f"{what} is {kind}, not a regular file; it was not opened", file=str(path)))
    if limit is not None and st.st_size > limit:
        raise S2SError(Problem(too_large_code, f"{what} is too large", file=str(path), actual=st.st_size, expected=f"<= {limit}"))
    return st


def read_regular(path: Path, *, limit: int, what: str = "file", too_large_code: str = "S2S-E050") -> bytes:
    """Bytes of the regular file `path`, at most `limit` of them: checked with stat
    before opening, opened non-blocking (a FIFO swapped in after the check cannot
    block) and checked again on the open descriptor; reads stop at `limit` + 1."""
    ensure_regular(path, what=what, limit=limit, too_large_code=too_large_code)
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_CLOEXEC", 0))
    try:
        st = os.fstat(fd)
        kind = special_file_kind(st.st_mode)
        if kind:
            raise S2SError(Problem("S2S-E017", f"{what} is {kind}, not a regular file", file=str(path)))
        chunks, total = [], 0
        while total <= limit:
            chunk = os.read(fd, min(1 << 24, limit + 1 - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
        if total > limit:
            raise S2SError(Problem(too_large_code, f"{what} is too large", file=str(path), expected=f"<= {limit}"))
        return b"".join(chunks)
    finally:
        os.close(fd)


def read_json_file(path: Path, *, code: str, what: str) -> Any:
    """A strict JSON file; unreadable or malformed raises `code` naming the file."""
    try:
        data = read_regular(Path(path), limit=MAX_JSON_BYTES, what=what, too_large_code=code)
    except (OSError, ValueError) as exc:
        reason = getattr(exc, "strerror", None) or str(exc)
        raise S2SError(Problem(code, f"cannot read {what}: {reason}", file=str(path))) from None
    return parse_json(data, file=str(path), code=code)


def read_checked(path: Path, schema_name: str, *, code: str, what: str) -> Any:
    """A user's JSON input file checked against its schema (schemas/`schema_name`).

    Raises S2SError with `code`, naming the file, and every schema violation with its
    JSON pointer, when the file is unreadable, not JSON, or breaks the schema."""
    doc = read_json_file(path, code=code, what=what)
    problems = schema_problems(doc, schema_name, file=str(path), code=code)
    if problems:
        raise S2SError(problems)
    return doc


def read_catalog(path: Path, *, schema_name: str, items: str, code: str, what: str) -> tuple[list[Any], Path]:
    """A catalog document {"format": ..., items: [...]} checked against its schema:
    its items and its folder."""
    doc = read_checked(path, schema_name, code=code, what=what)
    return doc[items], Path(path).parent.resolve()


def schemas_dir() -> Path:
    """schemas/ of the repository (editable install) or the copy packed into the wheel."""
    here = Path(__file__).resolve().parent
    for candidate in (here / "schemas", here.parents[1] / "schemas"):
        if (candidate / "bundle.schema.json").is_file():
            return candidate
    raise FileNotFoundError("schemas/ not found beside the sketch2scene package")


# Schemas whose keywords mean the same in draft 7 as in 2020-12 (no prefixItems,
# unevaluated*, dynamic refs, format): a valid document is confirmed by fastjsonschema's
# compiled validator (far faster on a million trees); only an invalid one goes
# through jsonschema for its full list of problems.
_FAST_SCHEMAS = frozenset({"placements.schema.json"})


@lru_cache(maxsize=None)
def _fast_validator(schema_name: str):
    if schema_name not in _FAST_SCHEMAS:
        return None
    try:
        import fastjsonschema
    except ImportError:
        return None
    schema = json.loads((schemas_dir() / schema_name).read_text("utf-8"))
    schema["$schema"] = "http://json-schema.org/draft-07/schema#"
    return fastjsonschema.compile(schema)


def unknown_keys(doc: Any, schema_name: str) -> list[tuple[str, str | None]]:
    """Keys of `doc` its schema does not name, as (JSON pointer, the known key it most
    likely misspells or None), in document order. Where the schema allows extensions
    (`additionalProperties: true`) only keys close to a known one are returned: those
    are typos, the rest may be a tool's own data."""
    import difflib

    schema = validator_for(schema_name).schema
    out: list[tuple[str, str | None]] = []

    def walk(node: Any, sch: Any, pointer: str) -> None:
        if not isinstance(node, dict) or not isinstance(sch, dict) or "properties" not in sch:
            return
        known = list(sch["properties"])
        for key, value in node.items():
            if key in sch["properties"]:
                walk(value, sch["properties"][key], f"{pointer}/{key}")
                continue
            close = difflib.get_close_matches(key, known, n=1, cutoff=0.75)
            if close or sch.get("additionalProperties") is not True:
                out.append((f"{pointer}/{key}", close[0] if close else None))

    walk(doc, schema, "")
    return out


@lru_cache(maxsize=None)
def validator_for(schema_name: str):
    """The jsonschema Draft 2020-12 validator (format checks on) of schemas/`schema_name`,
    the schema itself checked first; one per schema for the process."""
    import jsonschema

    schema = json.loads((schemas_dir() / schema_name).read_text("utf-8"))
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema, format_checker=jsonschema.FormatChecker())


def schema_problems(doc: Any, schema_name: str, *, file: str, code: str = "S2S-E003",
                    code_for: Callable[[Any], str | None] | None = None) -> list[Problem]:
    """Every schema violation of `doc`, each with its JSON pointer, in a stable order.

    `code_for(error)` may give a more specific code than `code` for a jsonschema error.
    """
    fast = _fast_validator(schema_name)
    if fast is not None:
        import fastjsonschema

        try:
            fast(doc)
            return []
        except fastjsonschema.JsonSchemaException:
            pass  # invalid: jsonschema below finds every problem with its pointer
    problems = []
    errors = sorted(validator_for(schema_name).iter_errors(doc), key=lambda e: (list(map(str, e.absolute_path)), e.message))
    for err in errors[:200]:
        pointer = "/" + "/".join(str(p).replace("~", "~0").replace("/", "~1") for p in err.absolute_path)
        message = err.message if len(err.message) < 300 else err.message[:300] + "..."
        problems.append(Problem((code_for and code_for(err)) or code, message, file=file, pointer=pointer, expected=f"schema rule {err.validator}"))
    return problems
