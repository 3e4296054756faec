"""The generated fault suite (cases.py): each case runs the CLI in this process on a
fresh folder and must end as declared: the exit code, the error code in the message,
no traceback, one line per problem, nothing written outside the one output it may
write, an old bundle there intact when the run fails. A hang is turned into a
failure by an alarm (the suite never waits on a FIFO or /dev/zero)."""
from __future__ import annotations

import signal

import pytest

from sketch2scene.bundle.writer import write_bundle
from sketch2scene.cli import main
from sketch2scene.examples import example_bundle
from tests.hardening.faults import remove_tree, snapshot
from tests.hardening.fuzz.cases import World, all_cases
from tests.hardening.fuzz.conftest import OUTCOMES

CASES = {c.name: c for c in all_cases()}
CASE_SECONDS = 120  # a hang, not a timing: no case comes near it


@pytest.fixture(scope="module")
def world(tmp_path_factory) -> World:
    from sketch2scene.synth.render import synthesize
    from sketch2scene.synth.sketches import save_sketch
    from sketch2scene.synth.world import SynthOptions

    root = tmp_path_factory.mktemp("world")
    write_bundle(example_bundle(seed=3), root / "bundle")
    synthesize(root / "scene", SynthOptions(size_px=128, seed=2, n_buildings=2, n_trees=3))
    save_sketch(root / "sketch.png", "houses_only", 128, 0)
    return World(bundle=root / "bundle", scene=root / "scene", sketch=root / "sketch.png")


def _alarm(signum, frame):
    raise TimeoutError("case hung")


@pytest.mark.parametrize("name", sorted(CASES))
def test_fault_case(name, world, tmp_path, capsys, monkeypatch):
    case = CASES[name]
    root = tmp_path / "case"
    root.mkdir()
    argv = [str(a) for a in case.build(root, world)]
    before = snapshot(root)
    out = case.output
    old = {k: v for k, v in before.items() if out and (k == out or k.startswith(out + "/"))}
    if case.patch:
        case.patch(monkeypatch)
    capsys.readouterr()
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(CASE_SECONDS)
    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse usage errors
        rc = exc.code
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
        monkeypatch.undo()
    captured = capsys.readouterr()
    err = captured.err + captured.out  # validate prints its problems on stdout
    assert rc == case.rc, f"{name}: exit {rc} != {case.rc}\n{err[-3000:]}"
    assert "Traceback" not in err
    if case.code:
        assert case.code in err, f"{name}: {case.code} not in\n{err[-3000:]}"
    if rc == 1:
        problem_lines = [ln for ln in err.splitlines() if "S2S-E" in ln]
        assert problem_lines and all(len(ln) < 2000 for ln in problem_lines)
    after = snapshot(root)
    outside = {k: v for k, v in after.items() if not (out and (k == out or k.startswith(out + "/")))}
    inside_before = {k: v for k, v in before.items() if not (out and (k == out or k.startswith(out + "/")))}
    assert outside == inside_before, f"{name}: wrote or removed outside its output: {sorted(set(outside) ^ set(inside_before))[:10]}"
    if rc != 0 and out:
        assert {k: v for k, v in after.items() if k == out or k.startswith(out + "/")} == old, f"{name}: the old output changed"
    OUTCOMES["clean refusal" if rc else "clean acceptance"] += 1
    remove_tree(root)
