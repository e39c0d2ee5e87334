"""``ocplan plan-scene`` / ``ocplan.pipeline.plan_scene``: scene -> grounding ->
problem -> plan -> validation (-> physics), with the models the oc domain ships."""
import json
import re

import pytest
from click.testing import CliRunner

from ocplan import generate
from ocplan.errors import InputError
from ocplan.pddl import parse_problem_file
from ocplan.pipeline import plan_scene
from ocplan.pipeline_command import plan_scene_command
from ocplan.scene import save_scene

REPO_ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]
PAPER_SCENE = REPO_ROOT / "domains/oc/paper-16.scene.json"
PAPER_PROBLEM = REPO_ROOT / "domains/oc/paper-16.pddl"


def _facts(problem):
    return {str(f) for f in problem.init}


def _atoms(text):
    return set(re.findall(r"\([a-z][^()]*\)", text))


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper") / "out"
    return plan_scene(PAPER_SCENE, out_dir=out), out


def test_the_paper_scene_grounds_to_the_shipped_problem_and_is_solved(paper_run):
    report, out = paper_run
    assert report.ok and report.exit_code == 0
    assert [s.name for s in report.stages] == ["ground", "solve", "validate"]
    written = parse_problem_file(out / "paper-16.pddl")
    shipped = parse_problem_file(PAPER_PROBLEM)
    assert _facts(written) == _facts(shipped)
    assert written.goal == shipped.goal
    assert len(report.solve.plan) <= 18
    assert report.validation.valid
    assert report.models_file.endswith("grounding-models.json.gz")


def test_the_report_file_holds_every_stage_and_the_unsure_queries(paper_run):
    report, out = paper_run
    data = json.loads((out / "report.json").read_text())
    assert data["format"] == "ocplan-plan-scene" and data["ok"] is True
    assert [s["name"] for s in data["stages"]] == ["ground", "solve", "validate"]
    assert all(s["seconds"] >= 0 for s in data["stages"])
    assert data["plan"] == [str(s) for s in report.solve.plan.steps]
    assert len(data["unsure"]) == data["stages"][0]["unsure"] == len(report.unsure)
    for query in data["unsure"]:
        assert re.fullmatch(r"\([a-z]+ \S+ \S+\)", query["atom"])
        assert query["how"] == "decoded" and isinstance(query["answer"], bool)
    assert (out / "paper-16.plan").read_text().startswith(";")


@pytest.mark.parametrize("seed", [0, 5])
def test_a_generated_scene_goes_through_to_the_generators_problem(tmp_path, seed):
    scene = generate.random_scene(3, seed, "all")
    scene_file = tmp_path / "s.scene.json"
    save_scene(generate.scene_file_content(scene), scene_file)
    report = plan_scene(scene_file, out_dir=tmp_path / "out")
    assert report.ok
    written = parse_problem_file(tmp_path / "out" / "s.pddl")
    assert _facts(written) == set(generate.oc_init(scene))
    assert _atoms(str(written.goal)) == _atoms(" ".join(generate.oc_goal(scene)))


def test_a_goal_of_ones_own(tmp_path):
    report = plan_scene(PAPER_SCENE, goal="(oc under c tablel)")
    assert report.ok
    assert "(oc under c tablel)" in report.problem_text
    last = report.solve.plan.steps[-1]
    assert str(last).startswith("(place") and " c tablel " in str(last)


def test_bad_input_is_one_error_and_nothing_is_overwritten(tmp_path):
    with pytest.raises(InputError, match="--goal"):
        plan_scene(PAPER_SCENE, goal="(oc under nosuchblock a)")
    with pytest.raises(InputError, match="no such domain file"):
        plan_scene(PAPER_SCENE, domain=str(tmp_path / "nope.pddl"))
    with pytest.raises(InputError):
        plan_scene(tmp_path / "missing.scene.json")
    out = tmp_path / "out"
    out.mkdir()
    mine = out / "paper-16.pddl"
    mine.write_text("my own problem\n")
    with pytest.raises(InputError, match="not overwritten"):
        plan_scene(PAPER_SCENE, out_dir=out)
    assert mine.read_text() == "my own problem\n"
    assert sorted(p.name for p in out.iterdir()) == ["paper-16.pddl"]


def test_an_unreachable_goal_is_a_failed_solve_stage_with_the_search_exit_code():
    report = plan_scene(PAPER_SCENE, goal="(isopposite on on)")
    assert not report.ok
    assert report.stages[-1].name == "solve" and not report.stages[-1].ok
    assert report.exit_code == 10  # proven unsolvable


def test_the_command_prints_the_plan_and_a_line_per_stage(tmp_path):
    result = CliRunner().invoke(plan_scene_command, [str(PAPER_SCENE), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["ok"] and len(data["plan"]) <= 18
    result = CliRunner().invoke(plan_scene_command, [str(tmp_path / "missing.json")])
    assert result.exit_code == 2
    assert "missing.json" in result.stderr and "Traceback" not in result.stderr


@pytest.mark.physics
def test_the_plan_is_valid_in_physics_and_rendered(tmp_path):
    report = plan_scene(PAPER_SCENE, physics=True, render_dir=tmp_path / "render", ask_oracle=True)
    assert report.ok, report.summary()
    assert [s.name for s in report.stages] == ["ground", "solve", "validate", "physics"]
    assert report.validation.physics.valid
    assert (tmp_path / "render" / "filmstrip.png").is_file()
    assert all(q["how"] == "asked the oracle" for q in report.unsure)
    assert _facts(parse_problem(report)) == _facts(parse_problem_file(PAPER_PROBLEM))


def parse_problem(report):
    from ocplan.pddl import parse_domain_file, parse_problem as parse

    return parse(report.problem_text, "<grounded>", parse_domain_file(report.domain_file))
