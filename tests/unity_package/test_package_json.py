"""The C# strict JSON reader (Runtime/Core/StrictJson.cs) accepts and refuses the same
texts as the Python one (jsonio.parse_json), with the same code: hand-picked cases
(Newtonsoft's leniencies: comments, single quotes, octal, trailing commas...) and
texts mutated at random from a valid document (seeded)."""
from __future__ import annotations

import json
import random
import subprocess
from pathlib import Path

import pytest

from sketch2scene.errors import S2SError
from sketch2scene.jsonio import parse_json
from tests.unity_package.test_csharp import build  # noqa: F401  (the compiled package, a fixture)

CASES = [
    '{"a": 1}', '[]', '{}', '"x"', '0', '-0', '1.5e3', '1E-2', 'true', 'null', ' \t\n{"a": [1, 2, {"b": null}]}\r\n',
    '{"a": "2024-05-01T12:00:00"}', '{"a": "\\u00e9\\n\\"\\\\\\/\\b\\f\\r\\t"}', '{"a": "\\ud800"}', '1' * 309, '-' + '9' * 309,
    # Newtonsoft takes these; JSON does not.
    '{"a": 01}', '{"a": 0x1F}', "{'a': 1}", '{a: 1}', '{"a": 1,}', '[1,]', '[1 2]', '{"a": 1} // c', '/* c */ {"a": 1}',
    '{"a": undefined}', '{"a": .5}', '{"a": 1.}', '{"a": +1}', '{"a": 1e}', '{"a": -}', '{"a": "tab\there"}',
    '{"a": "\\x41"}', '{"a": "\\u12"}', '{"a" 1}', '{"a": 1} {"b": 2}', '', '   ', '\ufeff{"a": 1}', '[1]]', '{"a": [}',
    '{"a": tru}', '{"a": True}', '{"a": nul}', '"unterminated', '{"a": 1, "a": 2}', '{"a": {"b": 1, "b": 2}}',
    # Non-finite: NaN and Infinity literals, numbers beyond the double range.
    '{"a": NaN}', '{"a": Infinity}', '{"a": -Infinity}', '[1e400]', '[-1e400]', '[' + '9' * 400 + '.0]', '[1e308]', '1' * 310, '[' + '1' * 400 + ']',
    '[' + '1' * 5000 + ']', '[' + '2' * 309 + ']',
    '[NaN, tru]', '[tru, NaN]',
    # Depth: 64 levels are fine, 65 are not, also when the text is broken later.
    '[' * 64 + ']' * 64, '[' * 65 + ']' * 65, '[' * 65, '[NaN, ' + '[' * 65, '["[[[[", ' + '[' * 63 + ']' * 64,
]


def _python_code(text: str) -> str | None:
    try:
        parse_json(text.encode("utf-8", "surrogatepass"), file="x.json", code="S2S-E002")
    except S2SError as exc:
        return exc.problems[0].code
    return None


def _random_texts(seed: int, n: int) -> list[str]:
    rng = random.Random(seed)
    base = json.dumps({"format": "x/1", "n": [1, -2.5, 3e2, 0], "s": "a\\\"b", "o": {"t": True, "f": False, "z": None}})
    alphabet = list('{}[],:"\\ 0123456789eE.-+ntrufalsNIy\'/*x\t\n')
    out = []
    for _ in range(n):
        chars = list(base)
        for _ in range(rng.randint(1, 3)):
            k = rng.randrange(len(chars) + 1)
            op = rng.random()
            if op < 0.4 and chars:
                chars[min(k, len(chars) - 1)] = rng.choice(alphabet)
            elif op < 0.7:
                chars.insert(k, rng.choice(alphabet))
            elif chars:
                del chars[min(k, len(chars) - 1)]
        out.append("".join(chars))
    return out


def _csharp_codes(build: Path, tmp: Path, texts: list[str]) -> list[str | None]:  # noqa: F811
    files = []
    for i, text in enumerate(texts):
        f = tmp / f"t{i:04d}.json"
        f.write_bytes(text.encode("utf-8", "surrogatepass"))
        files.append(str(f))
    proc = subprocess.run(["mono", str(build / "sketch2scene-tool.exe"), "parse-json", *files], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    codes = [json.loads(line)["code"] for line in proc.stdout.splitlines()]
    assert len(codes) == len(texts)
    return codes


def test_hand_picked_texts_give_the_same_code(build, tmp_path):  # noqa: F811
    cs = _csharp_codes(build, tmp_path, CASES)
    diff = [(t[:60], py, c) for t, py, c in zip(CASES, map(_python_code, CASES), cs) if py != c]
    assert diff == []
    # The cases mean something: each outcome occurs.
    assert {_python_code(t) for t in CASES} == {None, "S2S-E002", "S2S-E051"}


@pytest.mark.parametrize("seed", [1, 2])
def test_randomly_mutated_texts_give_the_same_code(build, tmp_path, seed):  # noqa: F811
    texts = _random_texts(seed, 400)
    cs = _csharp_codes(build, tmp_path, texts)
    py = [_python_code(t) for t in texts]
    diff = [(t, p, c) for t, p, c in zip(texts, py, cs) if p != c]
    assert diff == []
    assert py.count(None) > 20 and py.count("S2S-E002") > 100
