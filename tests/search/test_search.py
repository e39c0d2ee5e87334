import math
import time

import pytest

from ocplan.errors import InputError
from ocplan.search import HEURISTICS, SEARCHES, Status, solve_task

from search_randomtasks import random_task
from search_reference import optimal_cost, replay
from search_toytasks import (
    chain_task, counter_task, detour_task, door_task, grid_task,
    relaxed_solvable_unsolvable_task, relaxed_unreachable_task, zero_cost_task,
)

HEURISTIC_SEARCHES = ["astar", "wastar", "gbfs", "lazy_gbfs"]
ALL_CONFIGS = ([(s, h) for s in HEURISTIC_SEARCHES for h in HEURISTICS]
               + [("bfs", None), ("ucs", None)])
OPTIMAL_CONFIGS = [("astar", h) for h in ("blind", "goalbound", "hmax", "lmcut")] + [("ucs", None)]


def solve_checked(task, search, heuristic=None, **kw):
    r = solve_task(task, search, heuristic, **kw)
    if r.plan is not None:
        assert replay(task, r.plan), (search, heuristic)
        assert r.plan.cost == sum(
            next(o.cost for o in task.operators if (o.name, o.args) == (st.action, st.args))
            for st in r.plan.steps)
    return r


TOYS = [(detour_task(False), 3), (detour_task(True), 3), (chain_task(), 5),
        (zero_cost_task(), 2), (door_task(), 4), (grid_task(4), 6)]


@pytest.mark.parametrize("task,cost", TOYS, ids=lambda x: getattr(x, "name", str(x)))
@pytest.mark.parametrize("search,heuristic", ALL_CONFIGS)
def test_every_configuration_solves_the_toy_tasks(task, cost, search, heuristic):
    r = solve_checked(task, search, heuristic)
    assert r.solved
    assert r.plan.cost >= cost
    if r.status is Status.SOLVED_OPTIMALLY:
        assert r.plan.cost == cost
    if (search, heuristic) in OPTIMAL_CONFIGS:
        assert r.status is Status.SOLVED_OPTIMALLY


def test_bfs_is_optimal_only_with_uniform_costs():
    r = solve_checked(chain_task(), "bfs")
    assert r.status is Status.SOLVED and len(r.plan) == 1 and r.plan.cost == 10
    r = solve_checked(grid_task(4), "bfs")
    assert r.status is Status.SOLVED_OPTIMALLY and r.plan.cost == 6


def test_optimality_claims_follow_the_configuration():
    task = detour_task(False)
    assert solve_checked(task, "astar", "hff").status is Status.SOLVED
    assert solve_checked(task, "astar", "lmcut", weight=2).status is Status.SOLVED
    assert solve_checked(task, "wastar", "lmcut", weight=1).status is Status.SOLVED_OPTIMALLY
    assert solve_checked(task, "lazy_gbfs", "lmcut").status is Status.SOLVED


@pytest.mark.parametrize("seed", range(50))
def test_optimal_configurations_agree_with_brute_force(seed):
    costs = seed % 2 == 1
    task = random_task(seed, n_facts=8, n_ops=16, costs=costs, zero_costs=seed % 4 == 1)
    expected = optimal_cost(task)
    configs = OPTIMAL_CONFIGS + ([] if costs else [("bfs", None)])
    for search, heuristic in configs:
        r = solve_checked(task, search, heuristic)
        if expected is None:
            assert r.status is Status.UNSOLVABLE, (search, heuristic)
        else:
            assert r.status is Status.SOLVED_OPTIMALLY, (search, heuristic)
            assert r.plan.cost == expected, (search, heuristic)


@pytest.mark.parametrize("seed", range(30))
def test_satisficing_configurations_find_valid_plans_or_prove_unsolvability(seed):
    task = random_task(100 + seed, n_facts=8, n_ops=16, costs=seed % 3 == 0)
    solvable = optimal_cost(task) is not None
    for search, heuristic in ALL_CONFIGS:
        r = solve_checked(task, search, heuristic)
        assert r.solved == solvable, (search, heuristic)
        if not solvable:
            assert r.status is Status.UNSOLVABLE


@pytest.mark.parametrize("task", [relaxed_solvable_unsolvable_task(), relaxed_unreachable_task()],
                         ids=["trap", "dead"])
@pytest.mark.parametrize("search,heuristic", ALL_CONFIGS)
def test_unsolvable_tasks_are_proven_unsolvable(task, search, heuristic):
    r = solve_task(task, search, heuristic)
    assert r.status is Status.UNSOLVABLE and r.plan is None


@pytest.mark.parametrize("search,heuristic", ALL_CONFIGS)
def test_goal_true_initially_gives_the_empty_plan(search, heuristic):
    task = door_task()
    task = type(task)(task.facts, task.operators, init=0b0100, goal=(2,), goal_neg=(3,))
    r = solve_task(task, search, heuristic)
    assert r.solved and len(r.plan) == 0 and r.plan.cost == 0


@pytest.mark.parametrize("search,heuristic", [("bfs", None), ("ucs", None), ("astar", "hmax"), ("astar", "lmcut"),
                                              ("gbfs", "goalcount"), ("lazy_gbfs", "hff")])
def test_time_limit_is_respected(search, heuristic):
    task = counter_task(22)  # 4 million states, one plan at the very end
    t0 = time.perf_counter()
    r = solve_task(task, search, heuristic, time_limit=0.3)
    elapsed = time.perf_counter() - t0
    assert r.status is Status.TIMEOUT and r.plan is None
    assert elapsed < 1.5
    assert r.stats.expanded > 0


def test_state_and_memory_limits_give_memout():
    task = counter_task(22)
    r = solve_task(task, "bfs", max_states=5000)
    assert r.status is Status.MEMOUT and r.stats.extra["states"] <= 5000 + 300
    for search, heuristic in [("ucs", None), ("astar", "hmax"), ("gbfs", "goalcount"),
                              ("lazy_gbfs", "hff")]:
        r = solve_task(task, search, heuristic, memory_limit_mb=1)  # the interpreter uses more
        assert r.status is Status.MEMOUT, search


def test_zero_time_limit_times_out_at_once():
    assert solve_task(counter_task(16), "bfs", time_limit=0).status is Status.TIMEOUT


def test_counter_task_is_solved_exactly():
    r = solve_checked(counter_task(8), "lazy_gbfs", "hff")
    assert r.solved and len(r.plan) == 255


def test_progress_callback_is_called_with_statistics():
    calls = []
    r = solve_task(counter_task(14), "bfs", progress=calls.append, progress_interval=1024)
    assert r.solved
    assert len(calls) >= (1 << 14) // 1024 - 2
    assert all(set(c) >= {"expanded", "generated", "evaluated", "states", "seconds"}
               for c in calls)
    assert [c["expanded"] for c in calls] == sorted(c["expanded"] for c in calls)


def test_progress_is_reported_by_time_when_expansions_are_slow(monkeypatch):
    """Where a heuristic call takes tens of milliseconds, 16,384 expansions take
    minutes: a check after PROGRESS_EVERY_S without a report reports."""
    from ocplan.search import budget

    monkeypatch.setattr(budget, "PROGRESS_EVERY_S", 0.5)
    calls = []
    b = budget.Budget(progress=calls.append)
    assert b.check(1, 1, 1, 1) is None and calls == []
    time.sleep(0.55)
    assert b.check(2, 3, 2, 2) is None
    assert [(c["expanded"], c["generated"]) for c in calls] == [(2, 3)]
    b.check(3, 4, 3, 3)  # the next report is due 0.5 s after that one
    assert len(calls) == 1


def test_statistics_are_filled():
    r = solve_task(grid_task(5), "astar", "hmax")
    st = r.stats
    assert st.expanded > 0 and st.generated >= st.expanded and st.evaluated > 0
    assert st.search_seconds > 0 and st.extra["states"] >= st.expanded
    assert r.config == {"search": "astar", "heuristic": "hmax", "weight": 1.0,
                        "time_limit": None, "memory_limit_mb": None}


def test_defaults():
    r = solve_task(detour_task())
    assert r.config["search"] == "lazy_gbfs" and r.config["heuristic"] == "hff"
    assert r.config["preferred"] is True
    assert solve_task(detour_task(), "astar").config["heuristic"] == "lmcut"
    assert solve_task(detour_task(), "bfs", "hff").config["heuristic"] is None


@pytest.mark.parametrize("kwargs,words", [
    ({"search": "dfs"}, ["unknown search 'dfs'", "astar", "lazy_gbfs", "ucs"]),
    ({"heuristic": "hm"}, ["unknown heuristic 'hm'", "hmax", "lmcut", "goalcount"]),
    ({"search": "astar", "weight": 0.5}, ["weight"]),
    ({"search": "astar", "weight": math.inf}, ["weight"]),
    ({"search": "gbfs", "weight": 3}, ["takes no weight"]),
    ({"search": "astar", "preferred": True}, ["preferred"]),
    ({"time_limit": -1}, ["time limit"]),
    ({"memory_limit_mb": 0}, ["memory limit"]),
    ({"progress_interval": 1000}, ["power of two"]),
])
def test_bad_arguments_raise_input_error(kwargs, words):
    with pytest.raises(InputError) as e:
        solve_task(detour_task(), **kwargs)
    for w in words:
        assert w in str(e.value)


def test_registry_tables_name_what_users_type():
    assert set(SEARCHES) == {"astar", "wastar", "gbfs", "lazy_gbfs", "lama", "bfs", "ucs"}
    assert set(HEURISTICS) == {"blind", "goalcount", "goalbound", "goalpdb", "hmax", "hadd",
                               "hff", "lmcut", "lmcount"}
    assert HEURISTICS["lmcut"].admissible and not HEURISTICS["hff"].admissible
    assert HEURISTICS["goalpdb"].admissible
    assert HEURISTICS["hff"].preferred_operators


def test_eager_gbfs_with_preferred_operators():
    for seed in range(10):
        task = random_task(200 + seed, n_facts=8, n_ops=16)
        solvable = optimal_cost(task) is not None
        r = solve_checked(task, "gbfs", "hff", preferred=True)
        assert r.solved == solvable
        r = solve_checked(task, "lazy_gbfs", "hff", preferred=False)
        assert r.solved == solvable


class _UnsafePruning:
    """A heuristic that claims a dead end where there is none (h = inf on every
    state but the initial one) and says its dead ends are not safe."""

    name = "unsafe"
    admissible = False
    safe_dead_ends = False
    preferred_operators = False
    preferred_function = None

    def __init__(self, task):
        self.function = lambda s, init=task.init: 0 if s == init else math.inf


@pytest.mark.parametrize("search", ["astar", "gbfs", "lazy_gbfs"])
def test_unsafe_dead_end_pruning_gives_incomplete_not_unsolvable(search):
    from ocplan.search.astar import astar_search
    from ocplan.search.budget import Budget
    from ocplan.search.gbfs import greedy_best_first_search
    from ocplan.search.lazy import lazy_greedy_search

    task = grid_task(3)  # the goal is 4 steps away
    run = {"astar": astar_search, "gbfs": greedy_best_first_search,
           "lazy_gbfs": lazy_greedy_search}[search]
    r = run(task, _UnsafePruning(task), Budget())
    assert r.status is Status.UNSOLVED_INCOMPLETE and r.plan is None
    assert r.stats.extra["dead_ends"] > 0
