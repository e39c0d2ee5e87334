"""The goal bound: admissible and consistent against brute force (costs, zero
costs, negative goals, conditional effects, derived goals), never below blind."""
import random

import pytest

from ocplan.search.heuristics import BlindHeuristic
from ocplan.search.heuristics.goalbound import GoalBoundHeuristic
from ocplan.task.strips import Axiom, CondEffect, GroundTask, Operator

from search_randomtasks import random_task
from search_reference import optimal_cost, reachable_states


def with_conditional_effects(task: GroundTask, seed: int) -> GroundTask:
    """``task`` with a random conditional effect on some operators (ADL)."""
    rng = random.Random(seed)
    n = task.n_facts
    ops = []
    for op in task.operators:
        if rng.random() < 0.5:
            cond = CondEffect(tuple(rng.sample(range(n), rng.randint(0, 1))), (),
                              tuple(rng.sample(range(n), rng.randint(1, 3))), ())
            op = op.replace(effects=(cond,))
        ops.append(op)
    return task.replace(operators=tuple(ops))


def check(task: GroundTask) -> None:
    h = GoalBoundHeuristic(task)
    blind = BlindHeuristic(task)
    for s in reachable_states(task):
        hs = h(s)
        assert (hs == 0) == task.is_goal(s) or h.min_cost == 0
        assert hs >= blind(s)
        hstar = optimal_cost(task, s)
        if hstar is not None:
            assert hs <= hstar, (task.name, s)
        for o, op in enumerate(task.operators):  # consistent: h(s) <= c(o) + h(o(s))
            if task.applicable(s, o):
                assert hs <= op.cost + h(task.apply(s, o))


@pytest.mark.parametrize("seed", range(40))
@pytest.mark.parametrize("costs", [False, True])
def test_admissible_and_consistent_on_random_tasks(seed, costs):
    check(random_task(seed, n_facts=7, n_ops=14, costs=costs, zero_costs=costs))


@pytest.mark.parametrize("seed", range(30))
def test_conditional_effects_count_in_the_most_goals_per_step(seed):
    task = with_conditional_effects(random_task(seed, n_facts=7, n_ops=12), seed)
    check(task)


def test_the_bound_on_a_task_where_every_step_achieves_one_goal():
    # Four goal facts, each added by its own operator: h = the number still false.
    facts = tuple(("g", str(i)) for i in range(4))
    ops = tuple(Operator(f"set{i}", (), (), (), (i,), (), 2) for i in range(4))
    task = GroundTask(facts, ops, init=0b0001, goal=(0, 1, 2, 3), unit_cost=False)
    h = GoalBoundHeuristic(task)
    assert h.k == 1 and h(task.init) == 2 * 3 and h(0b1111) == 0
    # One operator adding two goal facts halves it (rounded up).
    both = ops + (Operator("set23", (), (), (), (2, 3), (), 2),)
    h = GoalBoundHeuristic(task.replace(operators=both))
    assert h.k == 2 and h(task.init) == 2 * 2 and h(0b0111) == 2


def test_derived_goals_do_not_count():
    # d <- a; the goal is d and b: one step (set a) makes d true without touching it.
    facts = (("a",), ("b",), ("d",))
    ops = (Operator("seta", (), (), (), (0,), ()), Operator("setb", (), (), (), (1,), ()))
    task = GroundTask(facts, ops, init=0, goal=(1, 2), axioms=(Axiom(2, (0,), ()),), derived=(2,))
    h = GoalBoundHeuristic(task)
    assert h(task.init) == 1 == optimal_cost(task) - 1  # b counts, d does not
    check(task)
