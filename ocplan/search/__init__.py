"""Search over a GroundTask: ``solve_task(task, search=..., heuristic=...)``.

    from ocplan.search import solve_task, Status
    result = solve_task(task)                      # lazy GBFS + hFF + preferred operators
    result = solve_task(task, "astar", "lmcut")    # optimal: Status.SOLVED_OPTIMALLY
    result.status, result.plan.cost, result.stats.expanded

Searches: lazy_gbfs (default), gbfs, astar, wastar, bfs, ucs.
Heuristics: blind, goalcount, goalbound, goalpdb, hmax, hadd, hff, lmcut, lmcount.
The package's modules, one line each: README.md in this folder; policy.py
decides what ``ocplan solve`` runs (the default and the --optimal policy).
"""
from ocplan.search.registry import HEURISTICS, SEARCHES, make_heuristic, solve_task
from ocplan.search.result import Plan, PlanStep, SearchResult, SearchStats, Status

__all__ = ["solve_task", "make_heuristic", "SEARCHES", "HEURISTICS", "Plan", "PlanStep",
           "SearchResult", "SearchStats", "Status"]
