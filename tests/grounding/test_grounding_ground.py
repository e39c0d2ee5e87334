"""``ocplan ground``: scene file + trained models -> oc planning problem."""
import json
import re

import pytest
from click.testing import CliRunner

from ocplan import generate
from ocplan.errors import InputError
from ocplan.grounding.commands import ground as ground_command
from ocplan.grounding.ground import run_ground
from ocplan.scene import save_scene

pytestmark = pytest.mark.physics

ROOT = __import__("pathlib").Path(__file__).resolve().parents[2]


def _init_facts(text):
    init = text.split("(:init", 1)[1].split("(:goal", 1)[0]
    return set(re.findall(r"\([a-z][^()]*\)", init))


def test_paper_16_scene_grounds_to_the_shipped_initial_state(stacking_models, tmp_path):
    models, _ = stacking_models
    out = tmp_path / "p16.pddl"
    result = run_ground(ROOT / "domains/oc/paper-16.scene.json", models, out)
    expected = _init_facts((ROOT / "domains/oc/paper-16.pddl").read_text())
    assert _init_facts(out.read_text()) == expected
    assert "(oc under a b) (oc on b a)" in result.text
    assert "(oc under d tabler) (oc on tabler d)" in result.text


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4, 5])
def test_generated_stacking_scenes_ground_to_the_generators_facts(stacking_models, tmp_path, seed):
    models, _ = stacking_models
    scene = generate.random_scene(4, seed, "all")
    path = tmp_path / "s.scene.json"
    save_scene(generate.scene_file_content(scene), path)
    result = run_ground(path, models)
    assert set(result.state.facts) == set(generate.oc_init(scene))
    assert result.state.goal == generate.oc_goal(scene)


def test_grounded_problem_is_solved_by_the_planner(stacking_models, tmp_path):
    from ocplan.api import solve

    models, _ = stacking_models
    scene = generate.random_scene(2, 3, "all")
    path = tmp_path / "two.scene.json"
    save_scene(generate.scene_file_content(scene), path)
    problem = tmp_path / "two.pddl"
    run_ground(path, models, problem)
    result = solve(problem, ROOT / "domains/oc/domain.pddl", time_limit=30)
    assert result.plan is not None and len(result.plan) > 0


def test_bad_inputs_are_clear_errors(stacking_models, tmp_path):
    models, _ = stacking_models
    scene_path = ROOT / "domains/oc/paper-16.scene.json"
    not_json = tmp_path / "bad.json"
    not_json.write_text("{oops")
    with pytest.raises(InputError, match="not valid JSON"):
        run_ground(not_json, models)
    data = json.loads(scene_path.read_text())
    del data["objects"][3]["size"]
    missing = tmp_path / "missing.json"
    missing.write_text(json.dumps(data))
    with pytest.raises(InputError, match="no field 'size'"):
        run_ground(missing, models)
    with pytest.raises(InputError, match="not an ocplan grounding-models file"):
        run_ground(scene_path, scene_path)  # a scene given as the models file


def test_paper_models_lack_the_side_faces(tmp_path):
    from ocplan.grounding.train import train_grounding

    models = tmp_path / "paper.json"
    train_grounding("paper", scenes=3, out=models)
    with pytest.raises(InputError, match="no model for the face"):
        run_ground(ROOT / "domains/oc/paper-16.scene.json", models)


def test_the_inputs_are_never_overwritten(stacking_models, tmp_path):
    models, _ = stacking_models
    scene = tmp_path / "s.scene.json"
    scene.write_text((ROOT / "domains/oc/paper-16.scene.json").read_text())
    before = scene.read_text()
    runner = CliRunner()
    result = runner.invoke(ground_command, [str(scene), "--models", str(models), "--out", str(scene)])
    assert isinstance(result.exception, InputError)
    assert "refusing to overwrite" in str(result.exception)
    assert scene.read_text() == before
    ok = runner.invoke(ground_command, [str(scene), "--models", str(models)])
    assert ok.exit_code == 0
    assert ok.output.lstrip().startswith("; Object-centered initial state")


def test_out_replaces_only_its_own_earlier_output(stacking_models, tmp_path):
    models, _ = stacking_models
    scene = ROOT / "domains/oc/paper-16.scene.json"
    out = tmp_path / "p.pddl"
    run_ground(scene, models, out)
    run_ground(scene, models, out)  # an earlier `ocplan ground` output may be replaced
    foreign = tmp_path / "notes.txt"
    foreign.write_text("my notes\n")
    with pytest.raises(InputError, match="not overwritten"):
        run_ground(scene, models, foreign)
    assert foreign.read_text() == "my notes\n"
    run_ground(scene, models, foreign, force=True)
    assert "(define (problem paper-16)" in foreign.read_text()


def test_decoding_uses_both_directions_of_a_contact():
    from ocplan.grounding.ground import decode_contacts
    from ocplan.grounding.grounder import Estimate
    from ocplan.grounding.predicate import ASK, FALSE, TRUE
    from ocplan.grounding.relations import FACES

    def est(face, x, y, p, decision):
        return Estimate((face, x, y), p, 1.0, decision, p)

    # b's side is unsure (best P+ 0.3 on "under"), but tablel is sure that b is on it
    estimates = [est(f, "b", "tablel", 0.3 if f == "under" else 0.05, ASK) for f in FACES]
    estimates += [est(f, "tablel", "b", 0.95 if f == "on" else 0.0, TRUE if f == "on" else FALSE) for f in FACES]
    # a pair nobody believes in: unsure with low P+ on both sides
    estimates += [est(f, "a", "c", 0.1, ASK) for f in FACES] + [est(f, "c", "a", 0.0, FALSE) for f in FACES]
    atoms = decode_contacts(estimates)
    assert atoms == {("under", "b", "tablel"), ("on", "tablel", "b")}


def test_a_held_block_grounds_with_the_oracle_answering_the_unsure_queries(stacking_models):
    from ocplan.grounding.ground import ground_scene, reference_state
    from ocplan.grounding.grounder import load_models
    from ocplan.grounding.oracle import GeometricOracle
    from ocplan.grounding.scenes import scene_stream

    models, _ = stacking_models
    grounder = load_models(models)
    oracle = GeometricOracle()
    held_scenes = [s for s in scene_stream("stacking", 99, 12) if s.meta["held"]][:3]
    assert held_scenes
    for scene in held_scenes:
        held = scene.meta["held"]
        state = ground_scene(scene, grounder, teacher=oracle)
        assert set(state.facts) == set(reference_state(scene, oracle).facts)
        assert f"(in hand {held})" in state.facts
        assert sum(f.startswith("(oc ") and f.endswith(f" {held} hand)") for f in state.facts) == 1
        assert not any(f.startswith(f"(force {held} ") for f in state.facts)
