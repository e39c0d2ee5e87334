"""The default satisficing configuration: what ``ocplan solve`` runs without options.

Lazy greedy best-first search with hFF and preferred operators, in two phases:

1. hFF as in FF (relaxed planning graph layers, achievers of least
   difficulty): the cheapest per state and the better guide on most tasks;
2. if phase 1 has stored ``FF_PHASE_STATES`` states without finding a plan, a
   fresh search with hFF from hadd best supporters (the relaxed plans of Fast
   Downward and pyperplan), which leaves plateaus where FF's choice stalls.

Measured in-process on the 98 IPC problems (10 s each): phase 1 alone solves
97 (not termes p05, where it stalls past 140k expansions), the hadd variant
alone 97 (not grid p03); the most states phase 1 needed on a solved problem
was about 13k (termes p04).  Tasks with action costs use hadd supporters from
the start (FF's layers count operators, not costs), so they have one phase.
Both phases share the time limit; the statistics add up both.
"""
from __future__ import annotations

import time

from ocplan.search.budget import Budget, ProgressCallback
from ocplan.search.heuristics.relaxation import HFFHeuristic
from ocplan.search.lazy import lazy_greedy_search
from ocplan.search.result import SearchResult, SearchStats, Status
from ocplan.search.successors import SuccessorGenerator
from ocplan.task.strips import GroundTask

FF_PHASE_STATES = 25_000  # about twice the most phase 1 needed on a solved IPC problem


def solve_default(task: GroundTask, time_limit: float | None = None,
                  memory_limit_mb: float | None = None,
                  progress: ProgressCallback | None = None,
                  ff_phase_states: int = FF_PHASE_STATES) -> SearchResult:
    """Lazy GBFS + hFF + preferred operators, FF's relaxed plans first (see the module)."""
    start = time.perf_counter()
    config = {"search": "lazy_gbfs", "heuristic": "hff", "preferred": True,
              "time_limit": time_limit, "memory_limit_mb": memory_limit_mb}
    try:
        successors = SuccessorGenerator(task)
        first_h = HFFHeuristic(task)
        if first_h.variant == "hadd":  # action costs: hadd supporters only
            result = lazy_greedy_search(task, first_h, Budget(time_limit, memory_limit_mb,
                                                              progress),
                                        successors=successors)
            result.config.update(config, phase="hadd")
            return result
        first = lazy_greedy_search(
            task, first_h, Budget(time_limit, memory_limit_mb, progress,
                                  max_states=ff_phase_states),
            successors=successors)
        if not (first.status is Status.MEMOUT
                and first.stats.extra.get("states", 0) > ff_phase_states):
            first.config.update(config, phase="ff")
            return first
        used = time.perf_counter() - start
        remaining = None if time_limit is None else max(0.0, time_limit - used)
        second = lazy_greedy_search(task, HFFHeuristic(task, variant="hadd"),
                                    Budget(remaining, memory_limit_mb, progress),
                                    successors=successors)
    except MemoryError:
        return SearchResult(Status.MEMOUT, None,
                            SearchStats(search_seconds=time.perf_counter() - start),
                            config={**config, "phase": "ff"})
    stats = second.stats
    stats.expanded += first.stats.expanded
    stats.generated += first.stats.generated
    stats.evaluated += first.stats.evaluated
    stats.search_seconds += used
    stats.extra.update(ff_phase_expanded=first.stats.expanded,
                       ff_phase_seconds=round(used, 6))
    second.config.update(config, phase="hadd after ff")
    return second
