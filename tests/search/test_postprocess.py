"""Greedy action elimination: shorter plans that stay valid."""
import pytest

from ocplan.api import solve
from ocplan.pddl import parse_domain, parse_problem
from ocplan.search.postprocess import eliminate_actions
from ocplan.search.result import Plan, PlanStep
from ocplan.task.instantiate import instantiate
from ocplan.validate.symbolic import validate_symbolic

DOMAIN = parse_domain("""(define (domain walk) (:requirements :strips)
  (:predicates (at ?x) (link ?x ?y) (visited ?x))
  (:action go :parameters (?x ?y) :precondition (and (at ?x) (link ?x ?y))
     :effect (and (at ?y) (visited ?y) (not (at ?x)))))""")
PROBLEM = parse_problem("""(define (problem p) (:domain walk) (:objects a b c)
  (:init (at a) (link a b) (link b a) (link b c) (link a c))
  (:goal (visited c)))""", "p", DOMAIN)


def test_a_detour_is_removed():
    task = instantiate(DOMAIN, PROBLEM)
    detour = Plan((PlanStep("go", ("a", "b")), PlanStep("go", ("b", "a")),
                   PlanStep("go", ("a", "b")), PlanStep("go", ("b", "c"))), 4)
    short = eliminate_actions(task, detour)
    assert [str(s) for s in short.steps] == ["(go a b)", "(go b c)"] and short.cost == 2
    assert validate_symbolic(DOMAIN, PROBLEM, list(short.steps)).valid


def test_a_plan_without_redundancy_is_kept():
    task = instantiate(DOMAIN, PROBLEM)
    plan = Plan((PlanStep("go", ("a", "c")),), 1)
    assert eliminate_actions(task, plan) == plan


@pytest.mark.parametrize("name", ["blocks/p03", "depot/p03", "gripper/p03", "logistics00/p03"])
def test_eliminated_ipc_plans_are_valid_and_not_longer(ipc_dir, name):
    problem = ipc_dir / f"{name}.pddl"
    raw = solve(problem, eliminate=False)
    short = solve(problem)
    assert len(short.plan) <= len(raw.plan) and short.cost <= raw.cost
    from ocplan.pddl import parse_domain_file, parse_problem_file

    dom = parse_domain_file(ipc_dir / name.split("/")[0] / "domain.pddl")
    assert validate_symbolic(dom, parse_problem_file(problem, dom), list(short.plan.steps)).valid
