"""Differential test: optimal plan costs of ocplan's admissible configurations
equal pyperplan's A* (hmax) optimum on small IPC problems (unit costs)."""
import logging

import pytest

from ocplan.pddl import parse_domain_file, parse_problem_file
from ocplan.search import Status, solve_task
from ocplan.task.instantiate import instantiate

from search_reference import replay

pyperplan_planner = pytest.importorskip("pyperplan.planner")

# Problems where pyperplan's A*+hmax needs at most about a second (measured).
PROBLEMS = [
    ("blocks", "p01"), ("blocks", "p02"), ("depot", "p01"), ("driverlog", "p01"),
    ("gripper", "p01"), ("gripper", "p02"), ("miconic", "p01"), ("miconic", "p02"),
    ("pipesworld-notankage", "p01"), ("pipesworld-notankage", "p02"), ("rovers", "p01"),
    ("rovers", "p02"), ("satellite", "p01"), ("storage", "p01"), ("storage", "p02"),
    ("tpp", "p01"), ("tpp", "p02"), ("visitall-opt11-strips", "p01"), ("zenotravel", "p01"),
]

# Blind searches expand 10^5 states or more here: keep the suite fast.
BLIND_TOO_SLOW = {("rovers", "p02"), ("pipesworld-notankage", "p02"), ("gripper", "p02")}


def pyperplan_optimum(domain_file, problem_file) -> int | None:
    logging.disable(logging.CRITICAL)
    try:
        plan = pyperplan_planner.search_plan(
            str(domain_file), str(problem_file), pyperplan_planner.SEARCHES["astar"],
            pyperplan_planner.HEURISTICS["hmax"])
    finally:
        logging.disable(logging.NOTSET)
    return None if plan is None else len(plan)


@pytest.mark.parametrize("domain,problem", PROBLEMS, ids=[f"{d}-{p}" for d, p in PROBLEMS])
def test_optimal_costs_equal_pyperplan(ipc_dir, domain, problem):
    domain_file = ipc_dir / domain / "domain.pddl"
    problem_file = ipc_dir / domain / f"{problem}.pddl"
    expected = pyperplan_optimum(domain_file, problem_file)
    assert expected is not None
    task = instantiate(parse_domain_file(domain_file), parse_problem_file(problem_file))
    configs = [("astar", "lmcut"), ("astar", "hmax"), ("astar", "goalbound")]
    if (domain, problem) not in BLIND_TOO_SLOW:
        configs += [("astar", "blind"), ("ucs", None), ("bfs", None)]
    for search, heuristic in configs:
        r = solve_task(task, search, heuristic, time_limit=60)
        assert r.status is Status.SOLVED_OPTIMALLY, (search, heuristic, r.status)
        assert r.plan.cost == expected, (search, heuristic)
        assert replay(task, r.plan)
    # The satisficing configurations find valid plans, never cheaper than optimal.
    for search, heuristic in [("lazy_gbfs", "hff"), ("gbfs", "hff"), ("gbfs", "goalcount")]:
        r = solve_task(task, search, heuristic, time_limit=60)
        assert r.solved and r.plan.cost >= expected and replay(task, r.plan)
