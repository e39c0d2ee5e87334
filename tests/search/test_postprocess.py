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
    short = eliminate_actions(task, detour, neighbourhood=False)
    assert [str(s) for s in short.steps] == ["(go a b)", "(go b c)"] and short.cost == 2
    assert validate_symbolic(DOMAIN, PROBLEM, list(short.steps)).valid


def test_the_neighbourhood_search_finds_a_different_shortcut():
    # Elimination can only drop steps; the plan neighbourhood holds (go a c).
    task = instantiate(DOMAIN, PROBLEM)
    detour = Plan((PlanStep("go", ("a", "b")), PlanStep("go", ("b", "a")),
                   PlanStep("go", ("a", "b")), PlanStep("go", ("b", "c"))), 4)
    short = eliminate_actions(task, detour)
    assert [str(s) for s in short.steps] == ["(go a c)"] and short.cost == 1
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


def _random_walk_plan(task, rng, length):
    """A valid (often wasteful) plan: a random walk, then a BFS to the goal."""
    from collections import deque

    s, ops = task.init, []
    for _ in range(length):
        app = [o for o in range(len(task.operators)) if task.applicable(s, o)]
        if not app:
            break
        o = rng.choice(app)
        s = task.apply(s, o)
        ops.append(o)
    back, queue = {s: None}, deque([s])
    while queue:
        u = queue.popleft()
        if task.is_goal(u):
            tail = []
            while back[u] is not None:
                u, o = back[u]
                tail.append(o)
            return ops + tail[::-1]
        for o in range(len(task.operators)):
            if task.applicable(u, o):
                t = task.apply(u, o)
                if t not in back:
                    back[t] = (u, o)
                    queue.append(t)
    return None


@pytest.mark.parametrize("seed", range(40))
def test_post_processing_keeps_random_plans_valid_and_never_costlier(seed):
    import random

    from search_randomtasks import random_task

    task = random_task(seed, n_facts=8, n_ops=16, costs=seed % 2 == 1)
    rng = random.Random(seed)
    ops = _random_walk_plan(task, rng, 12)
    if ops is None:
        pytest.skip("goal unreachable after the walk")
    plan = Plan(tuple(PlanStep(task.operators[o].name, task.operators[o].args) for o in ops),
                sum(task.cost[o] for o in ops))
    for budget in (3, 2000):  # a tiny node budget cuts the neighbourhood short
        short = eliminate_actions(task, plan, max_nodes=budget)
        assert short.cost <= plan.cost
        index = {(op.name, op.args): i for i, op in enumerate(task.operators)}
        s = task.init
        for step in short.steps:
            o = index[(step.action, step.args)]
            assert task.applicable(s, o)
            s = task.apply(s, o)
        assert task.is_goal(s)
