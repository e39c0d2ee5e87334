"""The lama search's pieces added for the satisficing set (issue 14): negative
conditions as complement facts (ocplan.search.heuristics.negation), hadd
explorations taking equal costs last in, first out, the h^m=1 labels in
breadth-first rounds, and the default's lama search on big unit-cost tasks."""
from __future__ import annotations

import math

import pytest
from search_randomtasks import random_task
from search_reference import replay
from search_toytasks import door_task, relaxed_solvable_unsolvable_task

from ocplan.search import policy
from ocplan.search.heuristics.hff import HFFHeuristic
from ocplan.search.heuristics.landmarks import LandmarkCountHeuristic, LandmarkGraph
from ocplan.search.heuristics.negation import negated_facts, negation_view
from ocplan.search.heuristics.relaxation import HAddHeuristic
from ocplan.search.registry import solve_task
from ocplan.search.result import Status
from search_reference import reachable_states


def test_negation_view_lifts_states_and_keeps_operator_ids():
    task = door_task()
    view, lift = negation_view(task)
    n = task.n_facts
    assert negated_facts(task) == [0, 1, 2, 3]  # preconditions of take-key, enter; the goal
    assert view.n_facts == 2 * n and len(view.operators) == len(task.operators)
    assert not view.goal_neg and set(view.goal) == {2, n + 3}
    for s in reachable_states(task):
        t = lift(s)
        assert t & ((1 << n) - 1) == s
        for f in negated_facts(task):
            assert (t >> (n + f) & 1) == (not s >> f & 1)
        for o in range(len(task.operators)):  # same applicability, same successors
            assert view.applicable(t, o) == task.applicable(s, o)
            if task.applicable(s, o):
                assert lift(task.apply(s, o)) == view.apply(t, o)
    # Nothing negated: the task itself.
    plain = random_task(0, neg=False)
    assert negation_view(plain) == (plain, None)


def test_complement_facts_find_dead_ends_the_plain_relaxation_misses():
    trap = relaxed_solvable_unsolvable_task()  # 'g' needs 'x' false, 'x' is never deleted
    assert HFFHeuristic(trap)(trap.init) < math.inf
    assert HFFHeuristic(trap, negation=True)(trap.init) == math.inf
    assert HFFHeuristic(trap, variant="hadd", negation=True, lifo=True)(trap.init) == math.inf


@pytest.mark.parametrize("seed", range(30))
def test_negation_dead_ends_are_true_and_finer(seed):
    task = random_task(seed, n_facts=7, n_ops=14)
    plain = HFFHeuristic(task, variant="hadd")
    neg = HFFHeuristic(task, variant="hadd", negation=True, lifo=True)
    goal_reachable = _backward_reachable(task)
    for s in reachable_states(task):
        if neg(s) == math.inf:
            assert s not in goal_reachable  # a true dead end
        if plain(s) == math.inf:
            assert neg(s) == math.inf


def _backward_reachable(task):
    """The reachable states from which a goal state is reachable."""
    states = set(reachable_states(task))
    good = {s for s in states if task.is_goal(s)}
    changed = True
    while changed:
        changed = False
        for s in states - good:
            if any(task.apply(s, o) in good for o in range(len(task.operators))
                   if task.applicable(s, o)):
                good.add(s)
                changed = True
    return good


@pytest.mark.parametrize("seed", range(30))
@pytest.mark.parametrize("costs", [False, True])
def test_lifo_relaxed_plans_are_relaxed_plans_of_the_same_hadd(seed, costs):
    task = random_task(seed, n_facts=7, n_ops=14, costs=costs, zero_costs=costs)
    fifo = HFFHeuristic(task, variant="hadd")
    lifo = HFFHeuristic(task, variant="hadd", lifo=True)
    hadd = HAddHeuristic(task)
    for s in reachable_states(task):
        h, plan = lifo.plan_function(s)
        assert (h == math.inf) == (fifo(s) == math.inf) == (hadd(s) == math.inf)
        if h == math.inf:
            continue
        assert h == sum(task.cost[o] for o in plan) <= hadd(s)
        # The plan reaches the goals in the relaxation (positive conditions only).
        reached, todo = s, set(plan)
        while todo:
            ready = [o for o in todo if reached & task.pre_mask[o] == task.pre_mask[o]]
            assert ready, "the relaxed plan is stuck"
            for o in ready:
                reached |= task.add_mask[o]
                todo.discard(o)
        assert reached & task.goal_mask == task.goal_mask


def _hm1_fix_point(graph):
    """The greatest fix point of the h^m=1 labels by plain iteration over all operators."""
    pre, adds = graph._pre, graph._adds
    n = graph.view.n_facts
    labels = [None] * n
    for f in range(n):
        if graph.view.init >> f & 1:
            labels[f] = 1 << f
    changed = True
    while changed:
        changed = False
        for o in range(len(pre)):
            if any(labels[q] is None for q in pre[o]):
                continue
            lo = 0
            for q in pre[o]:
                lo |= labels[q]
            for f in adds[o]:
                new = lo | (1 << f) if labels[f] is None else labels[f] & (lo | (1 << f))
                if new != labels[f]:
                    labels[f] = new
                    changed = True
    return labels


@pytest.mark.parametrize("seed", range(40))
def test_hm1_labels_in_rounds_are_the_greatest_fix_point(seed):
    task = random_task(seed, n_facts=9, n_ops=16)
    graph = LandmarkGraph(task)
    labels = graph._hm1_labels(graph.view.n_facts, [f for f in range(graph.view.n_facts)
                                                    if graph.view.init >> f & 1], math.inf)
    assert labels == _hm1_fix_point(graph)


def test_landmarks_include_complements_of_negated_preconditions():
    task = door_task()  # enter needs 'not locked': unlocking is a landmark, and its complement
    graph = LandmarkGraph(task)
    n = task.n_facts
    assert n + 0 in graph.landmarks  # not locked
    assert {1, 2} <= set(graph.landmarks)  # have-key, inside
    h = LandmarkCountHeuristic(task)
    assert h(task.init) > 0
    r = solve_task(task, "lama")
    assert r.status is Status.SOLVED and replay(task, r.plan) and r.plan.cost == 4


def test_default_runs_lama_on_big_unit_cost_tasks(monkeypatch):
    task = door_task()
    small = policy.solve_default(task)
    assert small.config["phase"] == "ff"
    monkeypatch.setattr(policy, "LAMA_MIN_OPERATORS", len(task.operators))
    big = policy.solve_default(task)
    assert big.config["phase"] == "lama" and big.config["search"] == "lama"
    assert big.status is Status.SOLVED and replay(task, big.plan)
    assert big.stats.extra["phases"][0]["name"] == "lama"
