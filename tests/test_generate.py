"""The stacking generator: determinism, one scene for both encodings, errors."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from ocplan import generate
from ocplan.errors import InputError
from ocplan.pddl import parse_domain_file, parse_problem_file
from ocplan.scene import load_scene

sys.path.insert(0, str(Path(__file__).resolve().parent / "domains"))
from simple_plan_check import Checker, sexpr  # noqa: E402


def _files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def _init(path: Path) -> set[tuple[str, ...]]:
    tree = sexpr(path)
    return {tuple(a) for a in next(p[1:] for p in tree[2:] if p[0] == ":init")}


def test_same_seed_gives_identical_files(tmp_path):
    a = generate.generate_stacking(4, 11, "both", tmp_path / "a")
    b = generate.generate_stacking(4, 11, "both", tmp_path / "b")
    assert a.name == b.name == "stacking-b4-s11"
    assert _files(tmp_path / "a") == _files(tmp_path / "b")
    assert set(_files(tmp_path / "a")) == {
        f"{enc}/{name}" for enc in ("oc", "hybrid")
        for name in ("domain.pddl", "stacking-b4-s11.pddl", "stacking-b4-s11.scene.json")}


def test_same_seed_is_independent_of_the_hash_seed(tmp_path):
    code = ("import sys; from ocplan.generate import generate_stacking; "
            "generate_stacking(5, 3, 'both', sys.argv[1])")
    for i, hash_seed in enumerate(("0", "12345")):
        subprocess.run([sys.executable, "-c", code, str(tmp_path / str(i))], check=True,
                       env={"PYTHONHASHSEED": hash_seed, "PATH": "/usr/bin:/bin"})
    assert _files(tmp_path / "0") == _files(tmp_path / "1")


def test_different_seeds_give_different_scenes():
    scenes = {(generate.random_scene(4, s).stacks, tuple(sorted(generate.random_scene(4, s).rotations.items())))
              for s in range(20)}
    assert len(scenes) > 15


def test_both_encodings_describe_the_same_scene(tmp_path):
    for seed in range(8):
        out = tmp_path / str(seed)
        generate.generate_stacking(4, seed, "both", out)
        name = f"stacking-b4-s{seed}"
        assert (out / "oc" / f"{name}.scene.json").read_bytes() == (out / "hybrid" / f"{name}.scene.json").read_bytes()
        oc, hybrid = _init(out / "oc" / f"{name}.pddl"), _init(out / "hybrid" / f"{name}.pddl")
        o2o = {(f[1], f[2]): f[3] for f in hybrid if f[0] == "o2o"}
        orientation = {f[1]: f[2] for f in hybrid if f[0] == "isoriented"}
        for block in "abcd":
            # what the block stands on, and with which of its own faces, agree
            support = next(f[3] for f in hybrid if f[:3] == ("ob", "under", block))
            down_face = o2o[("under", orientation[block])][2:]   # ocright -> right
            assert ("oc", down_face, block, support) in oc
            up_face = o2o[("on", orientation[block])][2:]
            assert ("force", block, up_face) in oc


def test_separate_runs_of_the_two_encodings_share_the_scene(tmp_path):
    generate.generate_stacking(4, 5, "oc", tmp_path / "x", orientations="observer")
    generate.generate_stacking(4, 5, "hybrid", tmp_path / "y")
    name = "stacking-b4-s5.scene.json"
    assert (tmp_path / "x" / "oc" / name).read_bytes() == (tmp_path / "y" / "hybrid" / name).read_bytes()


def test_oc_orientations_cover_all_24_rotations_and_every_face_down():
    seen = set()
    for seed in range(60):
        seen |= set(generate.random_scene(4, seed, "all").rotations.values())
    assert seen == set(generate.all_rotations())
    assert {generate.face_towards(r, generate.DOWN) for r in seen} == set(generate.FACES)
    observer = set()
    for seed in range(30):
        observer |= set(generate.random_scene(4, seed, "observer").rotations.values())
    assert observer == set(generate.HYBRID_ORIENTATIONS.values())


def test_rotations_are_the_24_proper_ones():
    rotations = generate.all_rotations()
    assert len(rotations) == len(set(rotations)) == 24
    assert all(generate.determinant(r) == 1 for r in rotations)
    assert set(generate.HYBRID_ORIENTATIONS.values()) <= set(rotations)


def test_oc_problem_facts_are_consistent(tmp_path):
    for seed in range(10):
        result = generate.generate_stacking(6, seed, "oc", tmp_path / str(seed))
        init = _init(result.problem_files["oc"])
        for block in "abcdef":
            faces = [f[1] for f in init if f[0] == "oc" and f[2] == block]
            assert sorted(faces) == sorted(generate.FACES)            # one fact per face
            forces = [f[2] for f in init if f[0] == "force" and f[1] == block]
            assert len(forces) == 1                                  # exactly one face points up
            touching = {f[1]: f[3] for f in init if f[0] == "oc" and f[2] == block}
            assert touching[forces[0]] == "air" or touching[forces[0]] in "abcdef"   # free or a block on it
            assert touching[generate.OPPOSITE[forces[0]]] != "air"                     # the down face rests
            assert sum(v != "air" for v in touching.values()) <= 2
        for fact in init:   # every contact is recorded from both sides
            if fact[0] == "oc" and fact[3] != "air":
                assert any(g[0] == "oc" and g[2] == fact[3] and g[3] == fact[2] for g in init)


def test_scene_file_matches_the_stacks(tmp_path):
    result = generate.generate_stacking(5, 2, "both", tmp_path)
    scene = load_scene(result.scene_files[0])
    stacks = scene.meta["stacks"]
    for part, blocks in stacks.items():
        table = scene.get(part)
        assert table.static and abs(table.position[2] + table.size[2] / 2) < 1e-9   # top at z = 0
        for level, name in enumerate(blocks):
            block = scene.get(name)
            assert block.position[0] == table.position[0]
            assert abs(block.position[2] - generate.BLOCK_SIZE * (level + 0.5)) < 1e-9
    assert sorted(n for blocks in stacks.values() for n in blocks) == list("abcde")


def test_generated_problems_parse_and_plans_check(tmp_path):
    from ocplan.api import solve

    for seed in (1, 2):
        result = generate.generate_stacking(3, seed, "both", tmp_path / str(seed))
        for enc, problem in result.problem_files.items():
            domain = result.domain_files[enc]
            parse_domain_file(domain), parse_problem_file(problem)
            solved = solve(problem, time_limit=30)
            steps = [(s.action, *s.args) for s in solved.plan]
            valid, message, _ = Checker(domain, problem).run(steps)
            assert valid, f"{enc} seed {seed}: {message}"


@pytest.mark.parametrize("blocks,encoding,orientations,fragment", [
    (0, "both", None, "--blocks must be a positive"),
    (-3, "oc", None, "--blocks must be a positive"),
    (27, "oc", None, "at most 26 blocks"),
    (4, "foo", None, "unknown encoding 'foo'"),
    (4, "oc", "sideways", "unknown orientation set"),
    (4, "hybrid", "all", "four observer orientations"),
    (4, "both", "all", "four observer orientations"),
])
def test_bad_arguments_raise_input_error(tmp_path, blocks, encoding, orientations, fragment):
    with pytest.raises(InputError, match=fragment):
        generate.generate_stacking(blocks, 1, encoding, tmp_path / "out", orientations)
    assert not (tmp_path / "out").exists()


def test_existing_files_are_not_overwritten_without_force(tmp_path):
    generate.generate_stacking(4, 1, "oc", tmp_path)
    problem = tmp_path / "oc" / "stacking-b4-s1.pddl"
    generate.generate_stacking(4, 1, "oc", tmp_path)           # the same content again: fine
    problem.write_text("my own notes\n")
    with pytest.raises(InputError, match="not overwritten"):
        generate.generate_stacking(4, 1, "oc", tmp_path)
    assert problem.read_text() == "my own notes\n"
    generate.generate_stacking(4, 1, "oc", tmp_path, force=True)
    assert problem.read_text().startswith("; Stacking problem")


def test_out_that_is_a_file_is_refused(tmp_path):
    target = tmp_path / "file"
    target.write_text("x")
    with pytest.raises(InputError, match="must be a directory"):
        generate.generate_stacking(2, 1, "oc", target)
    assert target.read_text() == "x"


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "ocplan", "generate", "stacking", *args],
                          capture_output=True, text=True, timeout=60)


def test_cli_writes_files_and_reports_them(tmp_path):
    run = _cli("--blocks", "3", "--seed", "4", "--encoding", "both", "--out", str(tmp_path))
    assert run.returncode == 0, run.stderr
    assert "oc/stacking-b3-s4.pddl" in run.stdout and "hybrid/stacking-b3-s4.pddl" in run.stdout
    scene = json.loads((tmp_path / "oc" / "stacking-b3-s4.scene.json").read_text())
    assert scene["meta"]["seed"] == 4 and scene["meta"]["goal_tower"] == ["a", "b", "c", "tabler"]


@pytest.mark.parametrize("args,fragment", [
    (["--blocks", "0"], "--blocks must be a positive"),
    (["--blocks", "40"], "at most 26 blocks"),
    (["--encoding", "xyz"], "unknown encoding"),
])
def test_cli_bad_arguments_give_one_line_and_exit_2(tmp_path, args, fragment):
    run = _cli(*args, "--out", str(tmp_path / "o"))
    assert run.returncode == 2
    assert fragment in run.stderr and "Traceback" not in run.stderr
    assert len(run.stderr.strip().splitlines()) == 1
