"""Which configuration runs: the one place that decides it (``run_configuration``).

* Nothing asked for: the default policy, ``solve_default`` (satisficing).
* ``--optimal`` alone: the optimal policy, ``solve_optimal``.
* A search, heuristic or weight named: exactly that one search
  (``ocplan.search.registry.solve_task``); a search left open is
  ``DEFAULT_SEARCH``, or ``OPTIMAL_SEARCH`` with ``--optimal``, and a heuristic
  left open the search's own default (hff, or lmcut for astar).

Both policies may run in two phases: the first is capped by a number of
states and, when the cap ends it (the internal ``Status.STATE_LIMIT``, which
never leaves this module), a fresh search runs for the rest of the time.
``_two_phases`` merges their statistics: counters and time cover both, and
``phases`` lists what each phase did.  ``config["phase"]`` names the phase that
produced the result.

**Default** (``solve_default``): lazy greedy best-first search with hFF and
preferred operators,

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

**Optimal** (``solve_optimal``): A* with LM-cut (orbit A* when the task
carries symmetry: ``ocplan.search.orbit``), or blind A* first where LM-cut is
costly (``COSTLY_LMCUT_WORK``), then LM-cut; on ADL tasks A* with hmax.
"""
from __future__ import annotations

import time

from ocplan.search.budget import DEFAULT_PROGRESS_INTERVAL, Budget, ProgressCallback
from ocplan.search.heuristics.base import INF
from ocplan.search.registry import DEFAULT_SEARCH, make_heuristic, run_search, solve_task
from ocplan.search.result import SearchResult, SearchStats, Status
from ocplan.task.strips import GroundTask

#: With ``--optimal`` and a heuristic but no search named: A* (weight 1, so an
#: admissible heuristic proves optimality).
OPTIMAL_SEARCH = "astar"
#: States the FF phase of the default policy may store before the hadd phase
#: takes over: about twice the most it needed on a solved IPC problem (13k).
FF_PHASE_STATES = 25_000
#: LM-cut is judged too costly per state when operators * h_LM-cut(init)
#: reaches this: one evaluation runs about h(init) cut rounds over all
#: operators.  Measured (bench/optimal_heuristics.py): paper-16 oc 146k and
#: hybrid 30k, grid p01 24k, miconic p04 35k against at most 8k on the other
#: 28 IPC problems tried, where LM-cut is the better choice.
COSTLY_LMCUT_WORK = 15_000
#: Real states (orbit members) the blind phase may cover before LM-cut takes
#: over: 2^20 with symmetry (orbit search stores about 100 bytes per real
#: state), 2^17 without (plain search is slower per state).
BLIND_REAL_STATES = 1 << 20
BLIND_PLAIN_STATES = 1 << 17


def run_configuration(task: GroundTask, search: str | None = None,
                      heuristic: str | None = None, weight: float | None = None,
                      optimal: bool = False, time_limit: float | None = None,
                      memory_limit_mb: float | None = None,
                      progress: ProgressCallback | None = None) -> SearchResult:
    """Run what ``ocplan solve`` runs for these options (see the module)."""
    limits = {"time_limit": time_limit, "memory_limit_mb": memory_limit_mb,
              "progress": progress}
    if search is None and heuristic is None:
        if optimal:
            return solve_optimal(task, **limits)
        if weight is None:
            return solve_default(task, **limits)
    return solve_task(task, search=search or (OPTIMAL_SEARCH if optimal else DEFAULT_SEARCH),
                      heuristic=heuristic, weight=weight, **limits)


def solve_default(task: GroundTask, time_limit: float | None = None,
                  memory_limit_mb: float | None = None,
                  progress: ProgressCallback | None = None,
                  ff_phase_states: int = FF_PHASE_STATES) -> SearchResult:
    """Lazy GBFS + hFF + preferred operators, FF's relaxed plans first (see the module)."""
    from ocplan.search.heuristics.relaxation import HFFHeuristic
    from ocplan.search.lazy import lazy_greedy_search
    from ocplan.search.successors import SuccessorGenerator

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
            result.config.update(config)
            return _one_phase(result, "hadd")
        first = lazy_greedy_search(
            task, first_h, Budget(time_limit, memory_limit_mb, progress,
                                  max_states=ff_phase_states),
            successors=successors)
        first.config.update(config)
        if first.status is not Status.STATE_LIMIT:
            return _one_phase(first, "ff")
        used = time.perf_counter() - start
        second = lazy_greedy_search(task, HFFHeuristic(task, variant="hadd"),
                                    Budget(_remaining(time_limit, start), memory_limit_mb,
                                           progress),
                                    successors=successors)
    except MemoryError:
        result = SearchResult(Status.MEMOUT, None,
                              SearchStats(search_seconds=time.perf_counter() - start),
                              config=config)
        return _one_phase(result, "ff")
    second.config.update(config)
    return _two_phases(first, second, "ff", "hadd", used)


def solve_optimal(task: GroundTask, time_limit: float | None = None,
                  memory_limit_mb: float | None = None,
                  progress: ProgressCallback | None = None,
                  blind_states: int | None = None) -> SearchResult:
    """What ``ocplan solve --optimal`` runs: A* with LM-cut (orbit A* when the
    task carries symmetry), unless LM-cut is costly here (operators *
    h_LM-cut(init) >= COSTLY_LMCUT_WORK): then A* with the blind heuristic
    first, until it solves the task or has covered ``blind_states`` real
    states, and A* with LM-cut for the rest of the time.  On paper-16 one
    LM-cut call takes 0.04-0.2 s and its initial value is 7-8 of 16, so blind
    search is ten times faster.  The choice depends on counts only
    (deterministic).  ADL tasks (conditional effects or axioms) get A* with
    hmax: LM-cut and the orbit search assume STRIPS, and hmax stays
    admissible with conditional effects and axioms relaxed
    (ocplan.search.heuristics.base)."""
    start = time.perf_counter()

    def astar(heuristic: str, max_states: int | None = None) -> SearchResult:
        return run_search(task, OPTIMAL_SEARCH, heuristic, None, None,
                          _remaining(time_limit, start), memory_limit_mb, progress,
                          DEFAULT_PROGRESS_INTERVAL, max_states)

    if task.is_adl:
        result = _one_phase(astar("hmax"), "hmax")
        result.config["phase"] = "hmax (ADL task: LM-cut needs STRIPS)"
        return result
    h0 = make_heuristic("lmcut", task)(task.init)
    work = len(task.operators) * h0
    if h0 == INF or work < COSTLY_LMCUT_WORK:
        result = _one_phase(astar("lmcut"), "lmcut")
        result.stats.extra["lmcut_work"] = work
        return result
    if blind_states is None:
        blind_states = BLIND_PLAIN_STATES if task.symmetry is None else BLIND_REAL_STATES
    first = astar("blind", blind_states)
    first.stats.extra["lmcut_work"] = work
    if first.status is not Status.STATE_LIMIT:
        return _one_phase(first, "blind")
    used = time.perf_counter() - start
    second = astar("lmcut")
    second.stats.extra["lmcut_work"] = work
    return _two_phases(first, second, "blind", "lmcut", used)


# --------------------------------------------------------------------------- phases

def _phase(name: str, stats: SearchStats, seconds: float) -> dict:
    return {"name": name, "expanded": stats.expanded, "generated": stats.generated,
            "evaluated": stats.evaluated, "seconds": round(seconds, 6)}


def _one_phase(result: SearchResult, name: str) -> SearchResult:
    """``result`` as the policy's answer from its only phase ``name``."""
    assert result.status is not Status.STATE_LIMIT, "a phase without a cap hit one"
    result.config["phase"] = name
    result.stats.extra["phases"] = [_phase(name, result.stats, result.stats.search_seconds)]
    return result


def _two_phases(first: SearchResult, second: SearchResult, first_name: str,
                second_name: str, first_seconds: float) -> SearchResult:
    """``second``, its statistics covering both phases: counters summed, the
    time from the policy's start (``first_seconds``: until the second phase
    began); ``phases`` says what each did, and ``<first>_phase_expanded`` and
    ``<first>_phase_seconds`` stay as the README and scripts read them."""
    assert second.status is not Status.STATE_LIMIT, "a phase without a cap hit one"
    stats, done = second.stats, first.stats
    stats.extra["phases"] = [_phase(first_name, done, first_seconds),
                             _phase(second_name, stats, stats.search_seconds)]
    stats.expanded += done.expanded
    stats.generated += done.generated
    stats.evaluated += done.evaluated
    stats.search_seconds += first_seconds
    stats.extra[f"{first_name}_phase_expanded"] = done.expanded
    stats.extra[f"{first_name}_phase_seconds"] = round(first_seconds, 6)
    second.config["phase"] = f"{second_name} after {first_name}"
    return second


def _remaining(time_limit: float | None, start: float) -> float | None:
    return None if time_limit is None else max(0.0, time_limit - (time.perf_counter() - start))
