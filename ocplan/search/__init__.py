"""Search over a GroundTask: ``solve_task(task, search=..., heuristic=...)``.

    from ocplan.search import solve_task, Status
    result = solve_task(task)                      # lazy GBFS + hFF + preferred operators
    result = solve_task(task, "astar", "lmcut")    # optimal: Status.SOLVED_OPTIMALLY
    result.status, result.plan.cost, result.stats.expanded

Searches: lazy_gbfs (default), gbfs, astar, wastar, bfs, ucs.
Heuristics: blind, goalcount, hmax, hadd, hff, lmcut.
Layout: successors.py (compiled decision tree), rent.py (when to compile a tree),
space.py (state registry, plans),
astar.py, gbfs.py, lazy.py, bfs.py (searches), budget.py (limits, progress),
heuristics/ (one module per family), registry.py (names, properties, solve_task),
portfolio.py (the default configuration: lazy GBFS + hFF in two phases),
postprocess.py (satisficing plans shortened: action elimination, then plan
neighbourhood graph search; the api calls ``eliminate_actions``).
"""
from ocplan.search.registry import HEURISTICS, SEARCHES, make_heuristic, solve_task
from ocplan.search.result import Plan, PlanStep, SearchResult, SearchStats, Status

__all__ = ["solve_task", "make_heuristic", "SEARCHES", "HEURISTICS", "Plan", "PlanStep",
           "SearchResult", "SearchStats", "Status"]
