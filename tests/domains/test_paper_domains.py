"""The shipped pick/place domains: the paper's two 16-step plans, the Bidot set.

Plans are checked twice: by the small independent checker beside this file
(shares no code with ocplan) and by ocplan's symbolic validator.
"""
from __future__ import annotations

from pathlib import Path

import pytest

from simple_plan_check import Checker, read_plan, sexpr

from ocplan import generate
from ocplan.pddl import parse_domain_file, parse_problem_file
from ocplan.pddl.plans import read_plan_file
from ocplan.validate.symbolic import validate_symbolic

DOMAINS = Path(__file__).resolve().parents[2] / "domains"
PAPER = [("oc", "paper-16"), ("hybrid", "paper-16")]
BIDOT = [("bidot", f"p0{i}") for i in range(1, 7)]


def _files(domain: str, problem: str) -> tuple[Path, Path, Path]:
    folder = DOMAINS / domain
    return folder / "domain.pddl", folder / f"{problem}.pddl", folder / f"{problem}.plan"


@pytest.mark.parametrize("domain,problem", PAPER + BIDOT)
def test_shipped_plan_is_valid_by_independent_checker(domain, problem):
    dom, prob, plan = _files(domain, problem)
    valid, message, _ = Checker(dom, prob).run(read_plan(plan))
    assert valid, message


@pytest.mark.parametrize("domain,problem", PAPER + BIDOT)
def test_shipped_plan_is_valid_by_ocplan_validator(domain, problem):
    dom, prob, plan = _files(domain, problem)
    result = validate_symbolic(parse_domain_file(dom), parse_problem_file(prob), read_plan_file(plan).steps)
    assert result.valid, result.message


@pytest.mark.parametrize("domain", ["oc", "hybrid"])
def test_paper_plans_have_16_steps_as_printed(domain):
    steps = read_plan(_files(domain, "paper-16")[2])
    assert len(steps) == 16
    assert [s[0] for s in steps] == ["pick", "place"] * 8
    # the paper's abbreviations are expanded, its block and table names kept
    names = {arg for step in steps for arg in step[1:]}
    assert {"tablel", "tablem", "tabler", "a", "b", "c", "d"} <= names
    assert not names & {"ur", "us", "hl", "hr", "tl", "tm", "tr", "exmptyhand"}


@pytest.mark.parametrize("domain", ["oc", "hybrid"])
def test_mutated_paper_plans_fail_at_the_right_step(domain):
    dom, prob, plan = _files(domain, "paper-16")
    checker, steps = Checker(dom, prob), read_plan(plan)
    # dropping the first pick makes the first place inapplicable
    valid, message, _ = checker.run(steps[1:])
    assert not valid and message.startswith("step 1 ")
    # swapping steps 3 and 4: placing c before picking it
    swapped = steps[:2] + [steps[3], steps[2]] + steps[4:]
    valid, message, _ = checker.run(swapped)
    assert not valid and message.startswith("step 3 ")
    # without the last step the tower is not finished
    valid, message, _ = checker.run(steps[:-1])
    assert not valid and message.startswith("goal")
    result = validate_symbolic(parse_domain_file(dom), parse_problem_file(prob), read_plan_file(plan).steps[1:])
    assert not result.valid and result.failed_step == 1


def test_pick_from_an_obstructed_side_is_refused_in_oc():
    """Grasping c at its right face, where d stands, must fail (geometric consistency)."""
    dom, prob, _ = _files("oc", "paper-16")
    valid, message, _ = Checker(dom, prob).run([("pick", "right", "c", "b", "left", "left", "right")])
    assert not valid and "(oc right c air)" in message.replace("'", "").replace(",", "")


def test_picking_a_support_is_refused_in_both_encodings():
    """c supports d: picking c must fail (force consistency)."""
    dom, prob, _ = _files("oc", "paper-16")
    assert not Checker(dom, prob).run([("pick", "under", "c", "b", "left", "left", "right")])[0]
    dom, prob, _ = _files("hybrid", "paper-16")
    step = ("pick", "ocon", "c", "b", "horizright", "horizleft", "under", "on", "ocleft", "ocleft", "on")
    assert not Checker(dom, prob).run([step])[0]


@pytest.mark.parametrize("encoding", ["oc", "hybrid"])
def test_paper_16_initial_state_is_the_generators_encoding_of_the_paper_scene(encoding, tmp_path):
    """The hand-reconstructed initial state equals what the generator derives from
    rotations, so the README's conventions and the code agree."""
    written = tmp_path / "p.pddl"
    written.write_text(generate.problem_text(generate.PAPER_16, encoding, "paper-16"))
    ours, shipped = sexpr(written), sexpr(DOMAINS / encoding / "paper-16.pddl")
    as_set = lambda tree, key: {tuple(x) for x in next(p[1:] for p in tree[2:] if p[0] == key)}  # noqa: E731
    assert as_set(ours, ":init") == as_set(shipped, ":init")
    assert ours[-1] == shipped[-1]  # the goal


def test_paper_16_scene_files_match_the_paper_scene():
    import json

    expected = json.dumps(generate.scene_file_content(generate.PAPER_16).to_json(), indent=1) + "\n"
    for encoding in ("oc", "hybrid"):
        assert (DOMAINS / encoding / "paper-16.scene.json").read_text() == expected


def test_every_shipped_problem_parses_with_ocplan():
    for domain_file in sorted(DOMAINS.glob("*/domain.pddl")):
        domain = parse_domain_file(domain_file)
        problems = sorted(domain_file.parent.glob("*.pddl"))
        assert len(problems) > 1
        for problem_file in problems:
            if problem_file.name != "domain.pddl":
                assert parse_problem_file(problem_file).domain == domain.name


def test_bidot_unsolvable_flip_is_proven_unsolvable():
    from ocplan.api import solve
    from ocplan.search.result import Status

    result = solve(DOMAINS / "bidot" / "unsolvable-flip.pddl")
    assert result.status == Status.UNSOLVABLE
