"""The PyBullet replay: the paper's plans are physically consistent, mutated plans
and plans of weaker domains fail at the right step with the right check."""
import json
import time
from pathlib import Path

import numpy as np
import pytest

from ocplan.errors import InputError
from ocplan.pddl import parse_domain_file
from ocplan.pddl.plans import read_plan_file
from ocplan.scene import Scene, SceneObject, save_scene
from ocplan.validate import validate_plan
from ocplan.validate.mapping import load_mapping, mapping_from_json
from ocplan.validate.poses import (
    all_rotations, axis_vec, matrix_from_quaternion, quaternion_from_matrix, rotation_with_down,
)
from ocplan.validate.symbolic import SymbolicValidator
from ocplan.validate.world import world_from_facts

pytestmark = pytest.mark.physics

ROOT = Path(__file__).resolve().parents[2]
DOMAINS = ROOT / "domains"
DATA = Path(__file__).resolve().parent / "data"
FACE = {"oc": lambda f: f, "hybrid": lambda f: "oc" + f}


def paper_files(enc):
    return DOMAINS / enc / "domain.pddl", DOMAINS / enc / "paper-16.pddl", DOMAINS / enc / "paper-16.plan"


def replay(enc, steps=None, **kw):
    d, p, plan = paper_files(enc)
    return validate_plan(d, p, steps if steps is not None else plan, physics=True, **kw)


def paper_steps(enc):
    return list(read_plan_file(paper_files(enc)[2]).steps)


def retext(step, i, value):
    args = list(step.args)
    args[i] = value
    return step.replace(args=tuple(args), text="(" + " ".join([step.action, *args]) + ")")


def failed_checks(result, step):
    return {c.name for c in result.steps[step - 1].checks if not c.ok}


# ------------------------------------------------------------------ rotations and layout


def test_the_24_rotations():
    rots = all_rotations()
    assert len(rots) == 24 and len({r.tobytes() for r in rots}) == 24
    built = set()
    for down in ("+x", "-x", "+y", "-y", "+z", "-z"):
        for ref in ("+x", "-x", "+y", "-y", "+z", "-z"):
            if ref[1] == down[1]:
                continue
            R = rotation_with_down(axis_vec(down), local_ref=axis_vec(ref))
            assert round(np.linalg.det(R)) == 1
            assert np.allclose(R @ axis_vec(down), [0, 0, -1])
            built.add(R.tobytes())
            assert np.allclose(matrix_from_quaternion(quaternion_from_matrix(R)), R)
    assert built == {r.tobytes() for r in rots}


def test_oc_and_hybrid_paper_scenes_are_the_same_physical_scene():
    worlds = {}
    for enc in ("oc", "hybrid"):
        d, p, _ = paper_files(enc)
        dom = parse_domain_file(str(d))
        from ocplan.pddl import parse_problem_file
        checker = SymbolicValidator(dom, parse_problem_file(str(p), dom))
        mapping = load_mapping(DOMAINS / enc / "physics.json", dom)
        types = checker.object_type_closure()
        worlds[enc] = world_from_facts(mapping, checker.init, types)
    oc, hy = worlds["oc"], worlds["hybrid"]
    assert sorted(oc.poses) == sorted(hy.poses) == ["a", "b", "c", "d", "tablel", "tablem", "tabler"]
    for name in oc.poses:
        assert np.allclose(oc.poses[name].position, hy.poses[name].position), name
        # the same face down (yaw may differ: the oc encoding does not fix it)
        down = lambda R: np.round(R.T @ np.array([0, 0, -1.0]))   # noqa: E731
        assert np.array_equal(down(oc.poses[name].rotation), down(hy.poses[name].rotation)), name
    # d on c on b on tabler: three cubes high
    assert np.isclose(oc.poses["d"].position[2], 0.125)
    assert np.allclose(oc.poses["d"].position[:2], oc.poses["tabler"].position[:2])


def test_mapping_errors_are_clear():
    dom = parse_domain_file(str(DOMAINS / "oc" / "domain.pddl"))
    good = json.loads((DOMAINS / "oc" / "physics.json").read_text())
    mapping_from_json(good, "m.json", dom)
    bad = dict(good, actions={**good["actions"], "pick": {**good["actions"]["pick"], "object": "?thing"}})
    with pytest.raises(InputError, match=r"\?thing is not a parameter of 'pick'"):
        mapping_from_json(bad, "m.json", dom)
    with pytest.raises(InputError, match="no physical meaning for action"):
        mapping_from_json(dict(good, actions={"pick": good["actions"]["pick"]}), "m.json", dom)
    with pytest.raises(InputError, match="not an axis"):
        mapping_from_json(dict(good, faces={"on": "up"}), "m.json", dom)
    with pytest.raises(InputError, match="not a physics mapping"):
        mapping_from_json({"faces": {}}, "m.json", dom)


# ------------------------------------------------------------------ the paper's plans


@pytest.mark.parametrize("enc", ["oc", "hybrid"])
def test_paper_plan_is_physically_consistent_and_fast(enc):
    start = time.perf_counter()
    r = replay(enc)
    seconds = time.perf_counter() - start
    assert r.symbolic.valid and r.physics.valid, r.text()
    assert len(r.physics.steps) == 16
    assert all(s.geometric_ok and s.force_ok for s in r.physics.steps)
    kinds = [s.kind for s in r.physics.steps]
    assert kinds == ["pick", "place"] * 8
    assert 0 < r.physics.max_displacement_m < 1e-3     # resting contacts settle by micrometres
    assert seconds <= 3.0, f"{enc}: physics replay took {seconds:.2f} s"
    assert r.exit_code == 0


@pytest.mark.parametrize("enc", ["oc", "hybrid"])
def test_replay_is_deterministic(enc):
    a, b = replay(enc).to_json(), replay(enc).to_json()
    for r in (a, b):
        r["physics"].pop("seconds")
    assert a == b


# ------------------------------------------------------------------ mutated plans


@pytest.mark.parametrize("enc", ["oc", "hybrid"])
def test_dropped_step_fails_physically(enc):
    r = replay(enc, paper_steps(enc)[1:])          # place d without picking it up
    assert (r.symbolic.failed_step, r.physics.failed_step) == (1, 1)
    assert r.physics.check == "object-in-hand" and r.physics.reason.value == "geometry"
    s = paper_steps(enc)
    r = replay(enc, s[:4] + s[5:])                 # step 5 (pick b) dropped: place b fails
    assert (r.symbolic.failed_step, r.physics.failed_step) == (5, 5)
    assert r.physics.check == "object-in-hand"


@pytest.mark.parametrize("enc", ["oc", "hybrid"])
def test_swapped_steps_fail_physically(enc):
    s = paper_steps(enc)
    s[0], s[2] = s[2], s[0]                        # pick c while d stands on it
    r = replay(enc, s)
    assert (r.symbolic.failed_step, r.physics.failed_step) == (1, 1)
    assert "supports-nothing" in failed_checks(r.physics, 1)
    assert r.physics.steps[0].force_ok is False
    s = paper_steps(enc)
    s[2], s[3] = s[3], s[2]                        # place c before picking it
    r = replay(enc, s)
    assert (r.symbolic.failed_step, r.physics.failed_step) == (3, 3)
    assert r.physics.check == "object-in-hand"


@pytest.mark.parametrize("enc", ["oc", "hybrid"])
def test_changed_arguments_fail_physically(enc):
    f = FACE[enc]
    s = paper_steps(enc)
    s[0] = retext(s[0], 0, f("right"))             # grasp d at the face that lies on c
    r = replay(enc, s)
    assert (r.symbolic.failed_step, r.physics.failed_step) == (1, 1)
    assert r.physics.check == "grasp-face-free" and "blocked by c" in r.physics.message
    assert r.physics.steps[0].geometric_ok is False and r.physics.steps[0].force_ok is True

    s = paper_steps(enc)
    s[1] = retext(s[1], 2, "tabler")               # put d down where b stands
    r = replay(enc, s)
    assert (r.symbolic.failed_step, r.physics.failed_step) == (2, 2)
    assert {"location-face-free", "no-interpenetration"} <= failed_checks(r.physics, 2)

    s = paper_steps(enc)
    s[14] = retext(s[14], 2, "tabler")             # pick a from the wrong table part
    r = replay(enc, s)
    assert (r.symbolic.failed_step, r.physics.failed_step) == (15, 15)
    assert r.physics.check == "named-contact"


def test_place_on_a_face_that_does_not_point_up():
    s = paper_steps("oc")
    s[7] = retext(s[7], 4, "left")                 # d onto the side face of tabler... not modelled: up check
    r = replay("oc", s)
    assert (r.symbolic.failed_step, r.physics.failed_step) == (8, 8)
    assert r.physics.check == "location-face-up" and r.physics.reason.value == "force"


# ------------------------------------------------------------------ weaker domains


def weak(name, plan, problem="p01.pddl"):
    folder = DATA / name
    return validate_plan(folder / "domain.pddl", folder / problem, folder / plan, physics=True)


def test_weaker_domains_good_plans_pass():
    for name in ("bidot-stack", "naive-blocks"):
        r = weak(name, "good.plan")
        assert r.valid, r.text()


def test_bidot_operators_pick_a_block_that_carries_another():
    r = weak("bidot-stack", "pick-support.plan")
    assert r.symbolic.valid                          # Bidot's pick checks no support
    assert not r.physics.valid and r.physics.failed_step == 1
    assert {"grasp-face-free", "supports-nothing"} <= failed_checks(r.physics, 1)
    assert r.exit_code == 1


def test_bidot_operators_place_on_an_occupied_block():
    r = weak("bidot-stack", "place-occupied.plan")
    assert r.symbolic.valid                          # Bidot's place checks no clear location
    assert r.physics.failed_step == 2 and r.physics.check == "location-face-free"
    assert "no-interpenetration" in failed_checks(r.physics, 2)
    assert r.physics.steps[0].ok


def test_blocks_world_without_clear_is_caught_by_force():
    r = weak("naive-blocks", "p01.plan")
    assert r.symbolic.valid
    assert r.physics.failed_step == 1 and r.physics.check == "supports-nothing"
    step = r.physics.steps[0]
    assert step.geometric_ok and not step.force_ok   # the side grasp is free; b falls
    assert "rest-stays" in failed_checks(r.physics, 1)
    rest = next(c for c in step.checks if c.name == "rest-stays")
    assert rest.value > 0.01                        # b dropped by centimetres


def test_bidot_cups_and_trays():
    for plan in sorted((DOMAINS / "bidot").glob("p0*.plan")):
        r = validate_plan(DOMAINS / "bidot" / "domain.pddl", plan.with_suffix(".pddl"), plan, physics=True)
        assert r.valid, (plan.name, r.text())


# ------------------------------------------------------------------ scene files


def test_scene_file_is_used(tmp_path):
    """The same scene as the facts, but d shifted 4 cm over the edge of c: the replay
    must read the poses from the file and find that the scene does not even start at rest."""
    d, p, plan = paper_files("oc")
    dom = parse_domain_file(str(d))
    from ocplan.pddl import parse_problem_file
    checker = SymbolicValidator(dom, parse_problem_file(str(p), dom))
    mapping = load_mapping(DOMAINS / "oc" / "physics.json", dom)
    types = checker.object_type_closure()
    world = world_from_facts(mapping, checker.init, types)
    objs = []
    for name, pose in sorted(world.poses.items()):
        body = world.bodies[name]
        pos = pose.position.copy()
        if name == "d":
            pos[0] += 0.04                 # d overhangs c by 4 of its 5 cm: it cannot rest there
        objs.append(SceneObject(name, "table" if body.static else "block", "box", tuple(pos),
                                quaternion_from_matrix(pose.rotation), body.size, body.static, body.mass))
    scene = tmp_path / "paper-16.scene.json"
    save_scene(Scene(tuple(objs)), scene)
    r = validate_plan(d, p, plan, physics=True, scene=scene)
    assert r.physics.scene_source.startswith("scene file")
    assert not r.physics.valid and r.physics.failed_step == 1
    assert r.physics.check == "start-at-rest" and "d moved" in r.physics.message
    # the symbolic layout of the same problem passes
    assert validate_plan(d, p, plan, physics=True).physics.valid


def test_render_writes_a_png_per_step_and_a_filmstrip(tmp_path):
    r = replay("oc", paper_steps("oc")[:4], render_dir=tmp_path / "r")
    files = sorted(f.name for f in (tmp_path / "r").iterdir())
    assert files == ["filmstrip.png", "step-00.png", "step-01.png", "step-02.png", "step-03.png", "step-04.png"]
    assert r.physics.filmstrip.endswith("filmstrip.png")
    import matplotlib.image as mpimg
    img = mpimg.imread(tmp_path / "r" / "step-01.png")
    assert img.shape[0] > 100 and img.std() > 0.05     # not a blank picture


# ------------------------------------------------------------------ generated instances


@pytest.mark.parametrize("encoding, orientations, seed", [("both", "observer", 3), ("oc", "all", 2)])
def test_plans_found_for_generated_instances_pass_both_checks(tmp_path, encoding, orientations, seed):
    from ocplan import api
    from ocplan.generate import generate_stacking
    from ocplan.validate import validate_solution

    inst = generate_stacking(3, seed, encoding, tmp_path, orientations)
    for enc, problem in sorted(inst.problem_files.items()):
        result = api.solve(problem)
        assert result.plan is not None
        report = validate_solution(result, physics=True)
        assert report.valid, report.text()
        assert report.physics.scene_source.startswith("scene file")   # the generator's scene
        assert len(report.physics.steps) == len(result.plan.steps)


def test_wrongly_typed_face_fails_the_step_not_the_run():
    s = paper_steps("hybrid")
    s[0] = retext(s[0], 0, "left")          # an observer side where an object face belongs
    r = replay("hybrid", s)
    assert r.symbolic.reason.value == "wrong-type" and r.exit_code == 1
    assert r.physics.failed_step == 1 and r.physics.check == "face-name"


@pytest.mark.parametrize("enc", ["oc", "hybrid"])
def test_initial_state_with_a_block_in_the_hand(enc):
    """Start from the state after step 1 (d held): the rest of the plan replays from it."""
    from ocplan.pddl import parse_problem_file
    from ocplan.pddl.ast import Atom, Constant
    d, p, plan = paper_files(enc)
    dom = parse_domain_file(str(d))
    prob = parse_problem_file(str(p), dom)
    steps = paper_steps(enc)
    after_1 = SymbolicValidator(dom, prob).states(steps)[1]
    init = tuple(Atom(a[0], tuple(Constant(x) for x in a[1:])) for a in sorted(after_1))
    prob1 = prob.replace(init=init)
    r = validate_plan(dom, prob1, steps[1:], physics=True, domain_file=d)
    assert r.valid, r.text()
    assert r.physics.steps[0].kind == "place" and len(r.physics.steps) == 15
    r = validate_plan(dom, prob1, steps, physics=True, domain_file=d)   # picking again: the hand is full
    assert r.physics.failed_step == 1 and r.physics.check == "hand-empty"
