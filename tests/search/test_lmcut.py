"""LM-cut: admissible (<= h* on random tasks), at least as strong as known
values on IPC tasks, and its incremental parts (hmax update after a cut, the
delete-and-rederive cut) equal from-scratch references in every round."""
import math
import random

import pytest

from ocplan.pddl import parse_domain_file, parse_problem_file
from ocplan.search.heuristics import HMaxHeuristic, LMCutHeuristic
from ocplan.search.heuristics.lmcut import relaxed_operators
from ocplan.search.successors import SuccessorGenerator
from ocplan.task.instantiate import instantiate
from ocplan.task.strips import GroundTask

from search_lmcut_reference import check_round
from search_randomtasks import random_task
from search_reference import optimal_cost, reachable_states
from search_toytasks import op

# Initial LM-cut values at least these.  Reference values (initial h): pyperplan
# -H lmcut / Fast Downward lmcut() / h* (optimal cost, from Fast Downward A*).
# Before the fix ocplan had 8, 14, 21, 16 and 16 on these.
KNOWN = [
    ("visitall-opt11-strips", "p03", 24, 24),       # pyperplan 16-18, FD 24, h* 24
    ("pipesworld-notankage", "p04", 12, 13),        # pyperplan 11, FD 12, h* 13
    ("driverlog", "p04", 17, 22),                   # pyperplan 14-16, FD 17, h* 22
    ("satellite", "p05", 24, None),                 # pyperplan 23-25, FD 26
    ("depot", "p03", 20, 27),                       # FD 17, h* 27
]


def load(ipc_dir, domain, problem) -> GroundTask:
    return instantiate(parse_domain_file(ipc_dir / domain / "domain.pddl"),
                       parse_problem_file(ipc_dir / domain / f"{problem}.pddl"))


@pytest.mark.parametrize("domain,problem,at_least,optimum", KNOWN,
                         ids=[f"{d}-{p}" for d, p, _, _ in KNOWN])
def test_initial_value_at_least_known(ipc_dir, domain, problem, at_least, optimum):
    task = load(ipc_dir, domain, problem)
    h = LMCutHeuristic(task, check_round=check_round)(task.init)
    assert h >= at_least
    if optimum is not None:
        assert h <= optimum


def random_walk_states(task: GroundTask, n: int, seed: int = 0) -> list[int]:
    succ = SuccessorGenerator(task).function
    keep = [~d for d in task.del_mask]
    rng = random.Random(seed)
    states = []
    for _ in range(n):
        s = task.init
        for _ in range(rng.randrange(0, 12)):
            ops = succ(s)
            if not ops:
                break
            o = rng.choice(ops)
            s = (s & keep[o]) | task.add_mask[o]
        states.append(s)
    return states


@pytest.mark.parametrize("domain,problem", [
    ("blocks", "p02"), ("gripper", "p01"), ("logistics00", "p01"), ("mprime", "p01"),
    ("visitall-opt11-strips", "p02"), ("miconic", "p02"), ("depot", "p01"),
])
def test_incremental_parts_equal_references_on_ipc_states(ipc_dir, domain, problem):
    task = load(ipc_dir, domain, problem)
    checked = LMCutHeuristic(task, check_round=check_round)
    plain = LMCutHeuristic(task)
    hmax = HMaxHeuristic(task)
    for s in random_walk_states(task, 12):
        value = checked(s)  # check_round raises AssertionError on any mismatch
        assert value == plain(s)
        assert value >= hmax(s)


@pytest.mark.parametrize("seed", range(40))
@pytest.mark.parametrize("kind", ["unit", "costs", "zero_costs"])
def test_admissible_and_consistent_with_references_on_random_tasks(seed, kind):
    task = random_task(seed, n_facts=8, n_ops=18, neg=kind == "unit",
                       costs=kind != "unit", zero_costs=kind == "zero_costs")
    lmcut = LMCutHeuristic(task, check_round=check_round)
    hmax = HMaxHeuristic(task)
    for s in reachable_states(task):
        h = lmcut(s)
        hstar = optimal_cost(task, s)
        if hstar is None:
            continue
        assert h <= hstar, s
        assert h >= hmax(s), s
        assert (h == math.inf) == (hmax(s) == math.inf)


def test_fork_with_a_shared_achiever():
    """Goals a (cost 2) and b (cost 3), or both at once for 4: the cuts are
    {get-b, get-both} (3) and {get-a, get-both} (1), h = 4 = h*."""
    task = GroundTask(
        facts=(("s",), ("a",), ("b",)),
        operators=(op("get-a", pre=(0,), add=(1,), cost=2), op("get-b", pre=(0,), add=(2,), cost=3),
                   op("get-both", pre=(0,), add=(1, 2), cost=4)),
        init=0b001, goal=(1, 2), unit_cost=False)
    assert LMCutHeuristic(task, check_round=check_round)(task.init) == 4 == optimal_cost(task)


def visit_all_task(width: int, start: tuple[int, int]) -> GroundTask:
    """A robot on a width x width grid must visit every cell (as visitall)."""
    cells = [(x, y) for x in range(width) for y in range(width)]
    index = {c: i for i, c in enumerate(cells)}
    n = len(cells)
    facts = tuple(("at", str(c)) for c in cells) + tuple(("visited", str(c)) for c in cells)
    ops = []
    for (x, y) in cells:
        for t in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            if t in index:
                ops.append(op(f"move-{x}{y}-{t[0]}{t[1]}", pre=(index[(x, y)],),
                              add=(index[t], n + index[t]), delete=(index[(x, y)],)))
    s = index[start]
    return GroundTask(facts=facts, operators=tuple(ops), init=(1 << s) | (1 << (n + s)),
                      goal=tuple(range(n, 2 * n)))


@pytest.mark.parametrize("width,start", [(3, (1, 1)), (4, (1, 1)), (4, (0, 0)), (5, (2, 2))])
def test_visit_all_gets_one_landmark_per_cell(width, start):
    """h = cells - 1 (= h+; every unvisited cell needs its own move).  Keeping an
    already-cut goal as the precondition choice on ties merged landmarks:
    6, 11, 6 and 16 before the least-dropped tie rule."""
    task = visit_all_task(width, start)
    h = LMCutHeuristic(task, check_round=check_round)(task.init)
    assert h == width * width - 1
    if width == 3:
        assert h <= optimal_cost(task)


def test_relaxed_operators_drop_and_merge_exactly():
    task = GroundTask(
        facts=(("p",), ("q",), ("r",), ("s",)),
        operators=(op("a", pre=(0,), add=(1,), cost=3),
                   op("b", pre=(0,), add=(1,), delete=(0,), cost=2),
                   op("noop", pre=(0,), add=(0,), delete=(2,)), op("c", pre=(1,), add=(1, 2)),
                   op("d", pre=(2,), add=(3,))),
        init=0b0001, goal=(2,), unit_cost=False)
    pre, adds, costs = relaxed_operators(task)
    # a and b are the same relaxed operator (cost 2 kept); noop adds nothing
    # new; c's add of its own precondition is dropped; d only reaches s,
    # which no goal needs.
    assert list(zip(pre, adds, costs)) == [((0,), (1,), 2), ((1,), (2,), 1)]
    assert LMCutHeuristic(task)(task.init) == 3 == optimal_cost(task)
