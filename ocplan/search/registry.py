"""Names users type -> search and heuristic implementations, and ``solve_task``.

Each table entry declares its properties, so the CLI can list them and pick an
admissible configuration for ``--optimal``; the heuristic properties are read
from the heuristic classes themselves (one source of truth).
"""
from __future__ import annotations

import math
import time
TYPE_CHECKING = False
if TYPE_CHECKING:  # typing costs 4.5 ms at start-up; annotations only need it for checkers
    from typing import Any, Callable

    from ocplan.search.result import SearchResult

    SearchRunner = Callable[..., SearchResult]  # (task, h, budget, weight, preferred, successors)

from ocplan.errors import InputError
from ocplan.search.budget import DEFAULT_PROGRESS_INTERVAL, Budget, ProgressCallback
from ocplan.search.heuristics import (
    BlindHeuristic, GoalCountHeuristic, HAddHeuristic, HFFHeuristic, Heuristic,
    HMaxHeuristic, LMCutHeuristic,
)
from ocplan.search.heuristics.goalbound import GoalBoundHeuristic
from ocplan.search.heuristics.goalpdb import GoalPatternHeuristic
from ocplan.search.heuristics.landmarks import LandmarkCountHeuristic
from ocplan.search.result import SearchResult, SearchStats, Status
from ocplan.search.successors import SuccessorGenerator
from ocplan.task.strips import GroundTask


class HeuristicSpec:
    """A heuristic's name, class and description; properties from the class.
    (Plain classes here, not dataclasses: those cost start-up time.)"""

    __slots__ = ("name", "cls", "description")

    def __init__(self, name: str, cls: type[Heuristic], description: str) -> None:
        self.name, self.cls, self.description = name, cls, description

    @property
    def admissible(self) -> bool:
        return self.cls.admissible

    @property
    def consistent(self) -> bool:
        return self.cls.consistent

    @property
    def preferred_operators(self) -> bool:
        return self.cls.preferred_operators


class SearchSpec:
    """A search's name, implementation and declared properties.  ``run(task,
    heuristic, budget, weight, preferred, successors)`` runs it (the module is
    imported then, so start-up pays only for the search a solve uses).
    ``optimality``: when a found plan is proven optimal: "admissible" (weight
    1 and an admissible heuristic), "always", "uniform-cost" (all costs equal)
    or "never"."""

    __slots__ = ("name", "run", "description", "uses_heuristic", "default_heuristic",
                 "optimality", "default_weight", "default_preferred", "make_heuristic")

    def __init__(self, name: str, run: SearchRunner, description: str, uses_heuristic: bool,
                 default_heuristic: str | None, optimality: str,
                 default_weight: float | None = None,
                 default_preferred: bool | None = None,
                 make_heuristic: Callable[[str, GroundTask], Heuristic] | None = None) -> None:
        self.name, self.run, self.description = name, run, description
        self.uses_heuristic, self.default_heuristic = uses_heuristic, default_heuristic
        self.optimality = optimality
        self.default_weight = default_weight        # only searches with a weight
        self.default_preferred = default_preferred  # only searches with preferred ops
        # (name, task) -> the heuristic this search runs for the name (default:
        # ``make_heuristic``); lama's hFF is its own, and building the plain
        # one first would cost tidybot's 30,000 operators a tenth of a second.
        self.make_heuristic = make_heuristic


HEURISTICS: dict[str, HeuristicSpec] = {
    spec.name: spec for spec in (
        HeuristicSpec("blind", BlindHeuristic, "0 in goal states, else the cheapest operator cost"),
        HeuristicSpec("goalcount", GoalCountHeuristic, "number of unsatisfied goal literals"),
        HeuristicSpec("goalbound", GoalBoundHeuristic,
                      "unsatisfied goals over the most one operator satisfies, admissible"),
        HeuristicSpec("goalpdb", GoalPatternHeuristic,
                      "pattern databases over groups of goals, added up, admissible"),
        HeuristicSpec("hmax", HMaxHeuristic, "max cost of a goal in the delete relaxation"),
        HeuristicSpec("hadd", HAddHeuristic, "sum of goal costs in the delete relaxation"),
        HeuristicSpec("hff", HFFHeuristic, "cost of a relaxed plan (FF), preferred operators"),
        HeuristicSpec("lmcut", LMCutHeuristic, "landmark-cut, admissible"),
        HeuristicSpec("lmcount", LandmarkCountHeuristic,
                      "landmark count (LAMA), path-dependent in lazy_gbfs, preferred operators"),
    )
}


# --------------------------------------------------------------------------- searches
# Each takes (task, heuristic, budget, weight, preferred, successors) and
# ignores what it does not use; its module is imported when it runs.

def _lazy_gbfs(task, h, budget, weight, preferred, successors) -> SearchResult:
    from ocplan.search.lazy import lazy_greedy_search

    return lazy_greedy_search(task, h, budget, preferred, successors=successors)


def _lama(task, h, budget, weight, preferred, successors) -> SearchResult:
    # LAMA's first iteration: lazy GBFS with the named heuristic (hFF by
    # default, on unit costs as lama-first's: ``_lama_heuristic``) and lmcount
    # (unit counts) in alternating open lists, preferred operators of both,
    # boost 1000 (ocplan.search.lazy.lazy_alternation_search).
    return _alternation(task, h, budget, preferred, successors)


def _lama_heuristic(name: str, task: GroundTask) -> Heuristic:
    if name == "hff" and not task.unit_cost:
        # As lama-first (cost_type=one): hFF on unit costs, FF's relaxed plans.
        return HFFHeuristic(_unit_costs(task))
    return make_heuristic(name, task)


def _lama_first_heuristic(name: str, task: GroundTask) -> Heuristic:
    # The lama search with Fast Downward lama-first's hFF instead (the
    # default policy's on big unit-cost tasks, ocplan.search.policy): relaxed
    # plans of hadd best supporters on unit costs, facts of equal cost taken
    # last in, first out, negative conditions as complement facts.  On parking
    # and tidybot it needs a tenth of the evaluations of FF's relaxed plans
    # (or of hadd's first in, first out); on data-network p01 and floortile
    # p01 FF's do better (bench/results/sat/report.md).
    if name == "hff":
        return HFFHeuristic(_unit_costs(task), variant="hadd", negation=True, lifo=True)
    return make_heuristic(name, task)


def _unit_costs(task):
    if task.unit_cost:
        return task
    return task.replace(operators=tuple(o.replace(cost=1) for o in task.operators),
                        unit_cost=True)


def _alternation(task, h, budget, preferred, successors) -> SearchResult:
    from ocplan.search.lazy import lazy_alternation_search

    start = time.perf_counter()
    heuristics = [h] if isinstance(h, LandmarkCountHeuristic) else [
        h, LandmarkCountHeuristic(task, preferred=LANDMARK_PREFERRED)]
    graph = heuristics[-1].graph
    setup = time.perf_counter() - start
    result = lazy_alternation_search(task, heuristics, budget, preferred, successors=successors)
    result.stats.extra.update(heuristics=",".join(x.name for x in heuristics),
                              landmarks=len(graph.landmarks),
                              disjunctive_landmarks=len(graph.disjunctive),
                              landmark_orderings=len(graph.natural) + len(graph.greedy_necessary),
                              reasonable_orders=len(graph.reasonable),
                              landmark_seconds=graph.seconds,
                              lmcount_setup_seconds=setup)
    return result


def _gbfs(task, h, budget, weight, preferred, successors) -> SearchResult:
    from ocplan.search.gbfs import greedy_best_first_search

    return greedy_best_first_search(task, h, budget, preferred, successors=successors)


def _astar(task, h, budget, weight, preferred, successors) -> SearchResult:
    if weight == 1 and task.symmetry is not None:
        # A task from ocplan.search.symmetry.symmetric_instantiate: one state per orbit.
        from ocplan.search.orbit import orbit_astar_search

        return orbit_astar_search(task, h, budget, successors)
    return _wastar(task, h, budget, weight, preferred, successors)


def _wastar(task, h, budget, weight, preferred, successors) -> SearchResult:
    if isinstance(h, BlindHeuristic):
        # Blind A* orders by g (+ a constant off the goal): uniform-cost search
        # is the same order without a heuristic call per state, and with equal
        # positive costs breadth-first search is optimal too and needs no heap.
        from ocplan.search.bfs import uniform_costs

        blind = _bfs if uniform_costs(task) else _ucs
        result = blind(task, None, budget, weight, preferred, successors)
        result.stats.extra["algorithm"] = blind.__name__[1:]  # "bfs" or "ucs"
        return result
    from ocplan.search.astar import astar_search

    return astar_search(task, h, budget, weight, successors)


def _bfs(task, h, budget, weight, preferred, successors) -> SearchResult:
    from ocplan.search.bfs import breadth_first_search

    return breadth_first_search(task, budget, successors)


def _ucs(task, h, budget, weight, preferred, successors) -> SearchResult:
    from ocplan.search.bfs import uniform_cost_search

    return uniform_cost_search(task, budget, successors)


SEARCHES: dict[str, SearchSpec] = {
    spec.name: spec for spec in (
        SearchSpec("lazy_gbfs", _lazy_gbfs,
                   "lazy greedy best-first with preferred operators (default)",
                   True, "hff", "never", default_preferred=True),
        SearchSpec("lama", _lama,
                   "LAMA's first iteration: lazy greedy, hFF and lmcount alternating, "
                   "preferred operators", True, "hff", "never", default_preferred=True,
                   make_heuristic=_lama_heuristic),
        SearchSpec("gbfs", _gbfs, "eager greedy best-first", True, "hff", "never",
                   default_preferred=False),
        SearchSpec("astar", _astar, "A* (weight 1) or weighted A* (f = g + w*h)", True,
                   "lmcut", "admissible", default_weight=1.0),
        SearchSpec("wastar", _wastar, "weighted A*, default weight 5", True, "hff",
                   "admissible", default_weight=5.0),
        SearchSpec("bfs", _bfs, "breadth-first search (blind)", False, None, "uniform-cost"),
        SearchSpec("ucs", _ucs, "uniform-cost search (blind, Dijkstra)", False, None,
                   "always"),
    )
}

#: Searches only the policies run (ocplan.search.policy), not offered by name.
INTERNAL_SEARCHES: dict[str, SearchSpec] = {
    "lama_first": SearchSpec("lama_first", _lama,
                             "lama with lama-first's hFF (hadd supporters, ties last in first "
                             "out, negative conditions as facts)", True, "hff", "never",
                             default_preferred=True, make_heuristic=_lama_first_heuristic),
}

#: The search ``solve_task`` runs when none is named, and the one of the
#: default policy (ocplan.search.policy): lazy GBFS, satisficing and fast.
DEFAULT_SEARCH = "lazy_gbfs"
# Whether lmcount's preferred operators join hFF's in the lama search.
# lama-first takes hFF's only; with lmcount's too, the first plans on the
# shared sat set need a few % fewer expansions but two problems are lost at
# 25 s (parking p03, spider p01; bench/results/first-plan-switches.md).
LANDMARK_PREFERRED = False


def _names(table: dict) -> str:
    return ", ".join(table)


def make_heuristic(name: str, task: GroundTask) -> Heuristic:
    spec = HEURISTICS.get(name)
    if spec is None:
        raise InputError(f"unknown heuristic {name!r}; valid heuristics: {_names(HEURISTICS)}")
    return spec.cls(task)


def solve_task(task: GroundTask, search: str = DEFAULT_SEARCH, heuristic: str | None = None,
               weight: float | None = None, preferred: bool | None = None,
               time_limit: float | None = None, memory_limit_mb: float | None = None,
               progress: ProgressCallback | None = None,
               progress_interval: int = DEFAULT_PROGRESS_INTERVAL,
               max_states: int | None = None) -> SearchResult:
    """Search ``task`` with the named search and heuristic.

    ``heuristic=None`` takes the search's default (hff for the greedy searches,
    lmcut for astar); bfs and ucs ignore the heuristic.  ``weight`` is for astar and
    wastar, ``preferred`` (use preferred operators) for gbfs and lazy_gbfs.
    ``progress(info)`` (a dict: expanded, generated, evaluated, states, seconds)
    is called every ``progress_interval`` expansions (a power
    of two).  Limits cover the whole call, set-up included.  Bad names or values
    raise ``InputError``.  Reaching ``max_states`` stored states is MEMOUT.
    """
    result = run_search(task, search, heuristic, weight, preferred, time_limit,
                        memory_limit_mb, progress, progress_interval, max_states)
    if result.status is Status.STATE_LIMIT:  # to callers, a state cap is a memory limit
        result.status = Status.MEMOUT
    return result


def run_search(task: GroundTask, search: str, heuristic: str | None, weight: float | None,
               preferred: bool | None, time_limit: float | None,
               memory_limit_mb: float | None, progress: ProgressCallback | None,
               progress_interval: int, max_states: int | None) -> SearchResult:
    """``solve_task`` for the policies (ocplan.search.policy), every argument
    given: a ``max_states`` cap ends the search with the internal
    ``Status.STATE_LIMIT``, on which a policy starts its next phase."""
    spec = SEARCHES.get(search) or INTERNAL_SEARCHES.get(search)
    if spec is None:
        raise InputError(f"unknown search {search!r}; valid searches: {_names(SEARCHES)}")
    if heuristic is not None and heuristic not in HEURISTICS:
        raise InputError(f"unknown heuristic {heuristic!r}; valid heuristics: "
                         f"{_names(HEURISTICS)}")
    if weight is not None:
        if spec.default_weight is None and weight != 1:
            raise InputError(f"search {search!r} takes no weight; use astar or wastar")
        if not isinstance(weight, (int, float)) or not math.isfinite(weight) or weight < 1:
            raise InputError(f"weight must be a finite number >= 1, got {weight!r}")
    if preferred is not None and spec.default_preferred is None:
        raise InputError(f"search {search!r} does not use preferred operators; "
                         f"use gbfs or lazy_gbfs")
    if time_limit is not None and (not isinstance(time_limit, (int, float))
                                   or not time_limit >= 0):
        raise InputError(f"time limit must be a number >= 0, got {time_limit!r}")
    if memory_limit_mb is not None and (not isinstance(memory_limit_mb, (int, float))
                                        or not memory_limit_mb > 0):
        raise InputError(f"memory limit must be a positive number, got {memory_limit_mb!r}")
    # bfs and ucs ignore a heuristic (the CLI passes its default to every search).
    h_name = (heuristic or spec.default_heuristic) if spec.uses_heuristic else None
    w = float(weight if weight is not None else spec.default_weight or 1.0)
    pref = spec.default_preferred if preferred is None else preferred
    if pref and h_name is not None and not HEURISTICS[h_name].preferred_operators:
        pref = False  # heuristics without preferred operators: plain search
    config: dict[str, Any] = {"search": search, "heuristic": h_name}
    if spec.default_weight is not None:
        config["weight"] = w
    if spec.default_preferred is not None:
        config["preferred"] = bool(pref)
    config.update(time_limit=time_limit, memory_limit_mb=memory_limit_mb)

    budget = Budget(time_limit, memory_limit_mb, progress, progress_interval, max_states)
    try:
        t0 = time.perf_counter()
        successors = SuccessorGenerator(task)
        t1 = time.perf_counter()
        h = (spec.make_heuristic or make_heuristic)(h_name, task) if spec.uses_heuristic else None
        t2 = time.perf_counter()
        if budget.timed_out():  # set-up alone used the time
            result = SearchResult(Status.TIMEOUT, None,
                                  SearchStats(search_seconds=budget.elapsed()))
        else:
            result = spec.run(task, h, budget, w, bool(pref), successors)
    except MemoryError:
        result = SearchResult(Status.MEMOUT, None,
                              SearchStats(search_seconds=budget.elapsed()))
        t0 = t1 = t2 = 0.0
    result.config.update(config)
    result.stats.extra.setdefault("successor_generator_seconds", t1 - t0)
    result.stats.extra.setdefault("heuristic_setup_seconds", t2 - t1)
    return result
