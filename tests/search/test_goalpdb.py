"""The goal patterns (pattern databases over goal groups, uniform cost
partitioning): admissible and consistent against brute force, exact on tasks
whose goal groups are independent, stronger than the goal bound on the
paper's hybrid task, refused on ADL tasks."""
import pytest

from ocplan.errors import UnsupportedFeature
from ocplan.search.heuristics import goalpdb
from ocplan.search.heuristics.goalbound import GoalBoundHeuristic
from ocplan.search.heuristics.goalpdb import GoalPatternHeuristic, goal_groups, goal_patterns
from ocplan.task.strips import Axiom, GroundTask, Operator

from search_randomtasks import random_task
from search_reference import optimal_cost, reachable_states


def check(task: GroundTask) -> None:
    h = GoalPatternHeuristic(task)
    for s in reachable_states(task):
        hs = h(s)
        hstar = optimal_cost(task, s)
        if hstar is None:
            continue  # any value is admissible in a dead end
        assert hs <= hstar, (task.name, s)
        if task.is_goal(s):
            assert hs == 0
        for o, op in enumerate(task.operators):  # consistent: h(s) <= c(o) + h(o(s))
            if task.applicable(s, o):
                assert hs <= op.cost + h(task.apply(s, o)), (task.name, s, o)


@pytest.mark.parametrize("seed", range(40))
@pytest.mark.parametrize("costs", [False, True])
def test_admissible_and_consistent_on_random_tasks(seed, costs):
    check(random_task(seed, n_facts=7, n_ops=14, costs=costs, zero_costs=costs))


@pytest.mark.parametrize("seed", range(20))
def test_small_patterns_stay_admissible(seed, monkeypatch):
    """With patterns cut to two facts and to the goals alone (other
    preconditions dropped), the sum stays admissible and consistent."""
    monkeypatch.setattr(goalpdb, "MAX_PATTERN_FACTS", 2)
    check(random_task(seed, n_facts=8, n_ops=16, costs=True))


def independent_chains(n: int) -> GroundTask:
    """n independent 3-step chains a_i -> b_i -> c_i (goal: every c_i), each step
    needing a token t_i that only chain i's steps change: the groups are
    independent and each pattern holds its chain and token."""
    facts = []
    ops = []
    for i in range(n):
        a, b, c, t = (len(facts) + k for k in range(4))
        facts += [("a", str(i)), ("b", str(i)), ("c", str(i)), ("t", str(i))]
        ops += [Operator("ab", (str(i),), (a, t), (), (b,), (a, t), 2),
                Operator("give", (str(i),), (b,), (), (t,), (), 1),
                Operator("bc", (str(i),), (b, t), (), (c,), (b,), 3)]
    init = sum(1 << (4 * i) | 1 << (4 * i + 3) for i in range(n))
    return GroundTask(tuple(facts), tuple(ops), init=init,
                      goal=tuple(4 * i + 2 for i in range(n)), unit_cost=False)


def test_exact_on_independent_goal_groups():
    task = independent_chains(3)
    assert len(goal_groups(task)) == 3
    assert all(p.bit_count() >= 2 for p in goal_patterns(task))  # a goal and its needs
    h = GoalPatternHeuristic(task)
    assert h(task.init) == optimal_cost(task) == 3 * (2 + 1 + 3)
    check(task)


def test_stronger_than_the_goal_bound_on_the_paper_hybrid_task():
    from ocplan import api

    task = api.instantiate(None, "domains/hybrid/paper-16.pddl")
    patterns, bound = GoalPatternHeuristic(task), GoalBoundHeuristic(task)
    assert patterns(task.init) > bound(task.init)
    assert patterns(task.init) <= 16  # the proven optimum


def test_refused_on_adl_tasks():
    facts = (("a",), ("d",))
    ops = (Operator("seta", (), (), (), (0,), ()),)
    task = GroundTask(facts, ops, init=0, goal=(1,), axioms=(Axiom(1, (0,), ()),), derived=(1,))
    with pytest.raises(UnsupportedFeature):
        GoalPatternHeuristic(task)


def test_the_optimal_policy_takes_the_patterns_only_when_switched_on(monkeypatch):
    from ocplan import api
    from ocplan.search import policy

    task = api.instantiate(None, "domains/hybrid/paper-16.pddl")
    monkeypatch.setattr(policy, "GOAL_PATTERNS", False)
    assert policy.cheap_optimal_heuristic(task) == "goalbound"
    monkeypatch.setattr(policy, "GOAL_PATTERNS", True)
    assert policy.cheap_optimal_heuristic(task) == "goalpdb"  # 5 against the bound's 4
