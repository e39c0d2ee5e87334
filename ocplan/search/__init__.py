"""Search over a GroundTask: ``solve_task(task, search=..., heuristic=...)``.

Searches: lazy_gbfs (default), gbfs, astar, wastar, bfs, ucs.
Heuristics: blind, goalcount, hmax, hadd, hff, lmcut.
"""
from ocplan.search.registry import HEURISTICS, SEARCHES, make_heuristic, solve_task
from ocplan.search.result import Plan, PlanStep, SearchResult, SearchStats, Status

__all__ = ["solve_task", "make_heuristic", "SEARCHES", "HEURISTICS", "Plan", "PlanStep",
           "SearchResult", "SearchStats", "Status"]
