"""`Runtime/Core/BundleSchemas.cs`: the bundle's JSON Schemas (schemas/*.schema.json)
embedded verbatim in the Unity package, which interprets them (Runtime/Core/JsonSchema.cs),
so the C# validator applies the very rules the Python validator applies.

    python -m sketch2scene.upm.schemas unity_package           # (re)write the file
    python -m sketch2scene.upm.schemas --check unity_package   # exit 1 when it is stale
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Sequence

from ..jsonio import schemas_dir

TARGET = Path("Runtime/Core/BundleSchemas.cs")
# C# constant name -> schema file, in the order they appear in the generated file.
EMBEDDED = {"Manifest": "bundle.schema.json", "Placements": "placements.schema.json"}


def schemas_csharp() -> str:
    """BundleSchemas.cs's text: the EMBEDDED schemas as C# verbatim string constants."""
    lines = [
        "// Generated from schemas/*.schema.json by `make unity-meta` (python -m sketch2scene.upm.schemas). Do not edit.",
        "namespace Sketch2Scene.Core",
        "{",
        "    /// <summary>The bundle's JSON Schemas, verbatim; JsonSchema interprets them.</summary>",
        "    public static class BundleSchemas",
        "    {",
    ]
    for name, file in EMBEDDED.items():
        text = (schemas_dir() / file).read_text("utf-8")
        lines.append(f"        /// <summary>schemas/{file}</summary>")
        lines.append(f'        public const string {name} = @"' + text.replace('"', '""') + '";')
        lines.append("")
    lines[-1:] = ["    }", "}", ""]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """python -m sketch2scene.upm.schemas [--check] PACKAGE: (re)write BundleSchemas.cs, or exit 1 when stale."""
    parser = argparse.ArgumentParser(prog="python -m sketch2scene.upm.schemas", description=__doc__.split("\n\n")[0])
    parser.add_argument("package", type=Path, help="the Unity package folder")
    parser.add_argument("--check", action="store_true", help="exit 1 when the file differs, change nothing")
    args = parser.parse_args(argv)
    target = args.package / TARGET
    text = schemas_csharp()
    if args.check:
        if not target.is_file() or target.read_text("utf-8") != text:
            print(f"{target} is stale; run `make unity-meta`", file=sys.stderr)
            return 1
        return 0
    if not target.is_file() or target.read_text("utf-8") != text:
        target.write_text(text, "utf-8", newline="\n")
        print(f"wrote {target}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
