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
    from .validate import validate_bundle

    problems = validate_bundle(Path(args.bundle))
    errors = [p for p in problems if p.is_error]
    _print_problems(problems, args.json)
    if not args.json:
        print(f"{args.bundle}: {'valid' if not errors else f'INVALID, {len(errors)} error(s)'}")
    return 1 if errors else 0


def cmd_info(args) -> int:
    from .bundle.reader import read_bundle
    from .summary import bundle_summary, format_summary

    summary = bundle_summary(read_bundle(Path(args.bundle)))
    if args.json:
        print(json.dumps(summary, indent=2, sort_keys=True))
    else:
        print(format_summary(summary))
    return 0


def cmd_codes(args) -> int:
    from .errors import codes_document
    from .jsonio import schemas_dir

    text = codes_document()
    if args.write:
        (schemas_dir() / "error-codes.json").write_text(text, "utf-8")
    else:
        sys.stdout.write(text)
    return 0


def cmd_example(args) -> int:
    from .bundle.writer import write_bundle
    from .examples import example_bundle

    write_bundle(example_bundle(resolution=args.resolution, n_layers=args.layers, seed=args.seed), Path(args.output))
    print(f"wrote example bundle {args.output}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="sketch2scene", description="Compile sketches and scene-understanding outputs into Unity-ready bundles.")
    p.add_argument("--version", action="version", version=f"sketch2scene {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    v = sub.add_parser("validate", help="check a bundle: schema, paths, hashes, sizes, splat sums, references")
    v.add_argument("bundle")
    v.add_argument("--json", action="store_true", help="machine-readable problems")
    v.set_defaults(func=cmd_validate)

    i = sub.add_parser("info", help="human summary of a bundle")
    i.add_argument("bundle")
    i.add_argument("--json", action="store_true")
    i.set_defaults(func=cmd_info)

    c = sub.add_parser("codes", help="print (or --write) schemas/error-codes.json")
    c.add_argument("--write", action="store_true")
    c.set_defaults(func=cmd_codes)

    e = sub.add_parser("example", help="write a small built-in example bundle")
    e.add_argument("-o", "--output", required=True)
    e.add_argument("--resolution", type=int, default=65)
    e.add_argument("--layers", type=int, default=4)
    e.add_argument("--seed", type=int, default=0)
    e.set_defaults(func=cmd_example)

    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except S2SError as exc:
        _print_problems(exc.problems, getattr(args, "json", False), out=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("interrupted; nothing was written", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
