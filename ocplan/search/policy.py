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

**Default** (``solve_default``) on unit-cost tasks: lazy greedy best-first
search with hFF and preferred operators (``_lazy_default``),

1. hFF as in FF (relaxed planning graph layers, achievers of least
   difficulty): the cheapest per state and the better guide on most tasks;
2. if phase 1 has stored ``FF_PHASE_STATES`` states without finding a plan, a
   fresh search with hFF from hadd best supporters (the relaxed plans of Fast
   Downward and pyperplan), which leaves plateaus where FF's choice stalls.

Measured in-process on the 98 IPC problems (10 s each): phase 1 alone solves
97 (not termes p05, where it stalls past 140k expansions), the hadd variant
alone 97 (not grid p03); the most states phase 1 needed on a solved problem
was about 13k (termes p04).  (``_lazy_default`` on a task with action costs
uses hadd supporters from the start, in one phase: FF's layers count
operators, not costs.)  Unit-cost tasks with at least ``LAMA_MIN_OPERATORS``
operators (none of the 98; parking and tidybot of the satisficing set) get
the lama search instead, in one phase (``_lama_default``): there an hFF call
costs milliseconds and the phases above run out of time long before lama
(hFF of hadd supporters, equal costs last in, first out, and lmcount, both
with negative conditions as complement facts) finds its plan.

**Default with action costs** (``solve_anytime``; any cost other than 1), an
anytime loop as in LAMA: costs mislead hadd-based hFF (parcprinter p01: h(init)
about 2 million, no plan in 25 s; with unit costs 0.03 s), so

1. iteration 1 is the lama search (lazy GBFS alternating hFF and lmcount,
   preferred operators of both: ``FIRST_SEARCH``) on the task with unit costs
   (``FIRST_COST_VIEW``, ``ocplan.search.anytime.cost_view``), as
   lama-first; its plan is re-costed with the real costs and shortened by
   action elimination;
2. then, while time remains, searches with the real costs that prune every
   state whose g reaches the best plan's cost (so each plan found is
   cheaper): lazy greedy, then lazy weighted A* with weights 5, 3, 2, 1, and
   1 again while it finds plans (``IMPROVE_WEIGHTS``), all with hFF on cost +
   1 (``IMPROVE_COST_VIEW``: zero-cost operators still count) and preferred
   operators (``ocplan.search.anytime.bounded_lazy_search``).  An iteration
   whose open lists run empty proves that no cheaper plan exists: the status
   is then SOLVED_OPTIMALLY and the loop ends; otherwise SOLVED.

The best plan is returned (``config["iteration"]`` says which iteration found
it, ``stats.extra["iterations"]`` lists each one, ``anytime_stop`` why the
loop ended).  With a time limit the loop runs until shortly before it
(``ANYTIME_RESERVE_S``); ocplan.api's backstop timer interrupting an
iteration keeps the plan found before.  Without a time limit the improving
iterations get budgets of states and of time (``IMPROVE_MIN_STATES``,
``IMPROVE_MIN_S``).  Unit-cost tasks never enter the loop.

**Optimal** (``solve_optimal``): A* with LM-cut (orbit A* when the task
carries symmetry: ``ocplan.search.orbit``), or, where LM-cut is costly
(``COSTLY_LMCUT_WORK``), A* with a cheap heuristic first
(``cheap_optimal_heuristic``: of blind, the goal bound and the goal patterns,
the one saying most in the initial state; "blind" below means that one), then
LM-cut, unless an LM-cut call costs more than ``LMCUT_SLOWDOWN_LIMIT`` blind
expansions (measured when the switch is due), or more than LM-cut is
expected to save (``expected_lmcut_cut``: the capped search's growth per
unit of f, raised to LM-cut's mean gain on sampled states): then blind A*
goes on uncapped.  LM-cut gets a bounded trial (``LMCUT_TRIAL_FACTOR``) and
blind A* goes on uncapped after it if it did not finish; ``phase_switch`` in the statistics
says which and why; on ADL tasks A* with hmax.  Called with ``symmetric``
(what ``ocplan solve --optimal`` does), it first runs blind A* on the task as
instantiated, without symmetry, for at most ``quick_blind_states`` states (a
small task is then solved before symmetry detection, which alone takes 10-50
ms), and only then builds the symmetric task and runs the above on it.
"""
from __future__ import annotations

import time
from collections.abc import Callable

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
#: (The "blind phase" here and below: the first phase, with the cheap
#: heuristic of ``cheap_optimal_heuristic``, the goal bound or blind.)
#: Real states (orbit members) the blind phase may cover before LM-cut takes
#: over: 2^20 with symmetry (orbit search stores about 100 bytes per real
#: state), 2^17 without (plain search is slower per state).
BLIND_REAL_STATES = 1 << 20
BLIND_PLAIN_STATES = 1 << 17
#: The optimal policy's look before symmetry detection: blind A* on the task
#: as instantiated, for at most QUICK_BLIND_STATES states and at most
#: QUICK_BLIND_WORK / operators (a blind expansion costs about one test per
#: operator): a few to a few tens of milliseconds, about what detecting and
#: using the symmetry costs (bench/results/metamorphic-ipc-quick-blind.md).
QUICK_BLIND_STATES = 5_000
QUICK_BLIND_WORK = 2_000_000
#: Whether the optimal policy's cheap heuristic may be the goal patterns
#: (``cheap_optimal_heuristic``).  On 5-block hybrid stacking they cut the
#: expansions 2.6-3.1x where the cheap phase finishes and the median time
#: 21.4 -> 18.6 s (with the LM-cut trial rule of ``expected_lmcut_cut``;
#: without that rule their dearer expansions invited LM-cut trials that cost
#: more than they saved: bench/results/stacking-optimal-b5-goalpdb.md).
GOAL_PATTERNS = True
#: When the blind phase reaches its cap, LM-cut takes over only if one LM-cut
#: call costs at most this many blind expansions; beyond, blind search goes on
#: uncapped.  LM-cut has to cut the search by at least that factor to pay, and
#: the cases that fell off the cliff were far beyond it: a 5-block hybrid task
#: written with tables typed as blocks expanded 162,816 states blind in 6.5 s
#: (40 us each), then LM-cut 548 states in 194 s (0.35 s each, 9,000 times
#: more), where blind A* alone proves the optimum in 66 s.
LMCUT_SLOWDOWN_LIMIT = 1000
#: The measurement: LM-cut on up to this many states of random walks, for at
#: most this long.
LMCUT_SAMPLE_STATES = 20
#: States of the same walks on which LM-cut's gain over the cheap heuristic
#: is measured (``lmcut_gain``), a fixed count: the estimate is deterministic.
LMCUT_GAIN_STATES = 8
LMCUT_SAMPLE_SECONDS = 1.0
#: The measured slowdown is a noisy estimate near the limit (a 5-block hybrid
#: stacking task measured 1032 at one load, under 1000 at another, and LM-cut
#: then ran out of a 120 s limit where blind A* proves the optimum in 33 s).
#: So LM-cut gets a trial of at most LMCUT_TRIAL_FACTOR times what the blind
#: phase took (at least LMCUT_TRIAL_MIN_S, at most half the time left); if it
#: has not finished, blind A* runs uncapped after it.  The worst case is then
#: about (1 + LMCUT_TRIAL_FACTOR) times the blind phase more than blind A*
#: alone, never an order of magnitude.
LMCUT_TRIAL_FACTOR = 3.0
LMCUT_TRIAL_MIN_S = 5.0
#: Unit-cost tasks with at least this many operators get the lama search
#: (``_lama_default``) instead of ``_lazy_default``: there one hFF call costs
#: milliseconds, and lama's landmarks and relaxed plans need far fewer of them
#: (parking and tidybot of the sat set: 6/6 solved at 30 s against 1/6;
#: bench/results/sat/report.md).  The biggest unit-cost task of the 98 IPC
#: problems (grid p04) has 10,382 operators, parking and tidybot 23,958 to
#: 31,104: the IPC problems keep ``_lazy_default``.
LAMA_MIN_OPERATORS = 20_000
#: The anytime default on tasks with action costs (``solve_anytime``): the
#: costs the first iteration plans with ("one": unit costs, "plusone": cost +
#: 1), the costs of the heuristic of the improving iterations, and their weights.
FIRST_COST_VIEW = "one"
#: The first iteration's search: "lama" (lazy GBFS alternating hFF and
#: lmcount, ``ocplan.search.lazy.lazy_alternation_search``) or "default"
#: (``_lazy_default``).  On the sat set (bench/results/sat/report.md, 30 s) the
#: loop solves 49/60 with "lama" first, 44/60 with "default" first (the
#: default as a whole 54/60 since big unit-cost tasks run lama, ``LAMA_MIN_OPERATORS``).
FIRST_SEARCH = "lama"
IMPROVE_COST_VIEW = "plusone"
IMPROVE_WEIGHTS = (5, 3, 2, 1)
#: With a time limit the improving iterations stop this much before it (the
#: answer still has to be post-processed and printed): the smaller of the two.
ANYTIME_RESERVE_S = 1.0
ANYTIME_RESERVE_SHARE = 0.05
#: Without a time limit the improving iterations together may store
#: max(IMPROVE_MIN_STATES, IMPROVE_STATES_FACTOR * the states the first
#: iteration evaluated), and run for at most the first iteration's time,
#: within [IMPROVE_MIN_S, IMPROVE_MAX_S] seconds: the state budget keeps the
#: answer independent of the machine where it binds first, the time budget
#: bounds the wait where evaluations are slow (hadd-based hFF on scanalyzer
#: p01: about 130 states a second).
IMPROVE_MIN_STATES = 20_000
IMPROVE_STATES_FACTOR = 4
IMPROVE_MIN_S = 5.0
IMPROVE_MAX_S = 60.0


def run_configuration(task: GroundTask, search: str | None = None,
                      heuristic: str | None = None, weight: float | None = None,
                      optimal: bool = False, time_limit: float | None = None,
                      memory_limit_mb: float | None = None,
                      progress: ProgressCallback | None = None,
                      symmetric: Callable[[], GroundTask] | None = None) -> SearchResult:
    """Run what ``ocplan solve`` runs for these options (see the module);
    ``symmetric``: for the optimal policy, how to build the task with its
    symmetry (``solve_optimal``)."""
    limits = {"time_limit": time_limit, "memory_limit_mb": memory_limit_mb,
              "progress": progress}
    if search is None and heuristic is None:
        if optimal:
            return solve_optimal(task, symmetric=symmetric, **limits)
        if weight is None:
            return solve_default(task, **limits)
    return solve_task(task, search=search or (OPTIMAL_SEARCH if optimal else DEFAULT_SEARCH),
                      heuristic=heuristic, weight=weight, **limits)


def solve_default(task: GroundTask, time_limit: float | None = None,
                  memory_limit_mb: float | None = None,
                  progress: ProgressCallback | None = None,
                  ff_phase_states: int = FF_PHASE_STATES,
                  improve_states: int | None = None) -> SearchResult:
    """The default policy (see the module): on unit-cost tasks the lazy GBFS
    of ``_lazy_default``; with action costs the anytime loop of
    ``solve_anytime`` (its first iteration is ``_lazy_default`` on the task
    with unit costs)."""
    if task.unit_cost:
        if len(task.operators) >= LAMA_MIN_OPERATORS:
            return _lama_default(task, time_limit, memory_limit_mb, progress)
        return _lazy_default(task, time_limit, memory_limit_mb, progress, ff_phase_states)
    return solve_anytime(task, time_limit, memory_limit_mb, progress, ff_phase_states,
                         improve_states)


def _lama_default(task: GroundTask, time_limit: float | None = None,
                  memory_limit_mb: float | None = None,
                  progress: ProgressCallback | None = None) -> SearchResult:
    """The lama search with lama-first's hFF (``registry._lama_first``), the
    default on big unit-cost tasks (``LAMA_MIN_OPERATORS``)."""
    result = run_search(task, "lama_first", None, None, None, time_limit, memory_limit_mb,
                        progress, DEFAULT_PROGRESS_INTERVAL, None)
    result.config.update(search="lama", heuristic="hff+lmcount", preferred=True)
    return _one_phase(result, "lama")


def _lazy_default(task: GroundTask, time_limit: float | None = None,
                  memory_limit_mb: float | None = None,
                  progress: ProgressCallback | None = None,
                  ff_phase_states: int = FF_PHASE_STATES,
                  successors=None) -> SearchResult:
    """Lazy GBFS + hFF + preferred operators, FF's relaxed plans first (see the module)."""
    from ocplan.search.heuristics.relaxation import HFFHeuristic
    from ocplan.search.lazy import lazy_greedy_search
    from ocplan.search.successors import SuccessorGenerator

    start = time.perf_counter()
    config = {"search": "lazy_gbfs", "heuristic": "hff", "preferred": True,
              "time_limit": time_limit, "memory_limit_mb": memory_limit_mb}
    try:
        successors = successors or SuccessorGenerator(task)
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


def quick_blind_states(task: GroundTask) -> int:
    """The state cap of the optimal policy's blind look before symmetry."""
    return min(QUICK_BLIND_STATES, QUICK_BLIND_WORK // max(1, len(task.operators)))


def solve_optimal(task: GroundTask, time_limit: float | None = None,
                  memory_limit_mb: float | None = None,
                  progress: ProgressCallback | None = None,
                  blind_states: int | None = None,
                  symmetric: Callable[[], GroundTask] | None = None) -> SearchResult:
    """What ``ocplan solve --optimal`` runs (see the module): ``_solve_optimal``
    on ``task``, or, given ``symmetric`` (a function building the task with its
    structural symmetry), a quick blind look at ``task`` first."""
    if symmetric is None:
        return _solve_optimal(task, time_limit, memory_limit_mb, progress, blind_states)
    if not task.is_adl:
        return _quick_blind_then_symmetric(task, symmetric, time_limit, memory_limit_mb,
                                           progress, blind_states)
    # An ADL task gets no symmetry: symmetric() only adds why, at once.
    task = symmetric()
    result = _solve_optimal(task, time_limit, memory_limit_mb, progress, blind_states)
    result.stats.extra.update(task.symmetry_info or {})
    return result


def _quick_blind_then_symmetric(task: GroundTask, symmetric: Callable[[], GroundTask],
                                time_limit: float | None, memory_limit_mb: float | None,
                                progress: ProgressCallback | None,
                                blind_states: int | None) -> SearchResult:
    """Blind A* on ``task`` (no symmetry) up to ``quick_blind_states``; if that
    does not end the search, ``_solve_optimal`` on ``symmetric()``.  The
    statistics then describe the symmetric task (its sizes and symmetry)."""
    start = time.perf_counter()
    quick = run_search(task, OPTIMAL_SEARCH, "blind", None, None, time_limit, memory_limit_mb,
                       progress, DEFAULT_PROGRESS_INTERVAL, quick_blind_states(task))
    if quick.status is not Status.STATE_LIMIT:
        return _one_phase(quick, "quick blind")
    try:
        closed = symmetric()
    except MemoryError:
        return _one_phase(SearchResult(Status.MEMOUT, None, quick.stats, quick.config),
                          "quick blind")
    used = time.perf_counter() - start
    rest = _solve_optimal(closed, _remaining(time_limit, start), memory_limit_mb, progress,
                          blind_states)
    result = _two_phases(quick, rest, "quick blind", rest.config.get("phase", ""),
                         used)
    result.stats.extra.update(facts=len(closed.facts), operators=len(closed.operators),
                              **(closed.symmetry_info or {}))
    return result


def _solve_optimal(task: GroundTask, time_limit: float | None = None,
                   memory_limit_mb: float | None = None,
                   progress: ProgressCallback | None = None,
                   blind_states: int | None = None) -> SearchResult:
    """What ``ocplan solve --optimal`` runs: A* with LM-cut (orbit A* when the
    task carries symmetry), unless LM-cut is costly here (operators *
    h_LM-cut(init) >= COSTLY_LMCUT_WORK): then A* with a cheap heuristic
    (``cheap_optimal_heuristic``) first, until it solves the task or has
    covered ``blind_states`` real states, and A* with LM-cut for the rest of
    the time.  On paper-16 one LM-cut call takes 0.04-0.2 s and its initial
    value is 7-8 of 16, so the cheap search is ten times faster.  The choice
    depends on counts only (deterministic).  ADL tasks (conditional effects or axioms) get A* with
    hmax: LM-cut and the orbit search assume STRIPS, and hmax stays
    admissible with conditional effects and axioms relaxed
    (ocplan.search.heuristics.base)."""
    start = time.perf_counter()

    def astar(heuristic: str, max_states: int | None = None, seconds: float | None = None) -> SearchResult:
        """A* for the time left, or ``seconds`` of it."""
        left = _remaining(time_limit, start)
        limit = seconds if left is None else left if seconds is None else min(seconds, left)
        return run_search(task, OPTIMAL_SEARCH, heuristic, None, None, limit, memory_limit_mb, progress,
                          DEFAULT_PROGRESS_INTERVAL, max_states)

    if task.is_adl:
        result = _one_phase(astar("hmax"), "hmax")
        result.config["phase"] = "hmax (ADL task: LM-cut needs STRIPS)"
        return result
    lmcut = make_heuristic("lmcut", task)
    h0 = lmcut(task.init)
    work = len(task.operators) * h0
    if h0 == INF or work < COSTLY_LMCUT_WORK:
        result = _one_phase(astar("lmcut"), "lmcut")
        result.stats.extra["lmcut_work"] = work
        return result
    if blind_states is None:
        blind_states = BLIND_PLAIN_STATES if task.symmetry is None else BLIND_REAL_STATES
    cheap = cheap_optimal_heuristic(task)
    first = astar(cheap, blind_states)
    first.stats.extra["lmcut_work"] = work
    if first.status is not Status.STATE_LIMIT:
        return _one_phase(first, cheap)
    used = time.perf_counter() - start
    per_eval = lmcut_seconds_per_state(task, lmcut)
    per_expansion = used / max(1, first.stats.expanded)
    slowdown = per_eval / max(per_expansion, 1e-9)
    why = (f"an LM-cut call costs {1e3 * per_eval:.2f} ms, {slowdown:.0f} {cheap} expansions "
           f"({1e6 * per_expansion:.1f} us each)")
    continued = cheap + "-continued"
    expected = None
    if slowdown <= LMCUT_SLOWDOWN_LIMIT:
        gain = lmcut_gain(task, lmcut, make_heuristic(cheap, task))
        expected = expected_lmcut_cut(first, gain)
        if expected is not None:
            why += (f"; LM-cut says {gain:.2f} more on sampled states, which should cut "
                    f"the expansions about {expected:.0f}x")
    if slowdown > LMCUT_SLOWDOWN_LIMIT or (expected is not None and expected < slowdown):
        # LM-cut would have to cut the search by that factor just to break
        # even (and is not expected to): keep the search that was working,
        # without its cap.
        second = astar(cheap)
        name = continued
        why = f"{cheap} continued: " + why
    else:
        trial = max(LMCUT_TRIAL_MIN_S, LMCUT_TRIAL_FACTOR * used)
        left = _remaining(time_limit, start)
        if left is not None:
            trial = min(trial, left / 2)
        second = astar("lmcut", seconds=trial)
        name = "lmcut"
        why = "LM-cut took over: " + why
        left = _remaining(time_limit, start)
        if second.status is Status.TIMEOUT and (left is None or left > 0):
            # fall back to what was working, without its cap
            tried = time.perf_counter() - start - used
            third = astar(cheap)
            result = _two_phases(first, second, cheap, "lmcut", used)
            result = _two_phases(result, third, "", continued, used + tried)
            result.stats.extra["lmcut_work"] = work
            result.stats.extra["phase_switch"] = (f"{why}; LM-cut had not finished after its {trial:.1f} s "
                                                  f"trial: {cheap} continued")
            return result
    second.stats.extra["lmcut_work"] = work
    result = _two_phases(first, second, cheap, name, used)
    result.stats.extra["phase_switch"] = why
    return result


def cheap_optimal_heuristic(task: GroundTask) -> str:
    """The optimal policy's heuristic where LM-cut is costly: of blind, the
    goal bound (``ocplan.search.heuristics.goalbound``) and, with
    ``GOAL_PATTERNS``, the goal patterns (``goalpdb``, STRIPS only), the one
    saying most in the initial state, the cheaper on ties (blind, whose A* is
    breadth-first search without a heap when the task has no symmetry, then
    the bound).  Measured (plain A*, 30 s):
    driverlog p03 9.5 s blind against 0.12 s with the bound, visitall p03
    timeout against 0.004 s, 5-block hybrid stacking (orbit A*) 795,659
    expansions against 116,612; where it prunes nothing the bound costs about
    1.8x per state (gripper p03)."""
    bound = make_heuristic("goalbound", task)
    # blind's value off the goal is the cheapest cost (0 in a goal state, as the bound's)
    name, best = "blind", bound.min_cost
    if bound(task.init) > best:
        name, best = "goalbound", bound(task.init)
    if not task.is_adl and GOAL_PATTERNS:
        patterns = make_heuristic("goalpdb", task)
        if patterns(task.init) > best:
            name = "goalpdb"
    return name


def sampled_states(task: GroundTask, seed: int = 0):
    """The states of seeded random walks from the initial state, endlessly
    (back to the initial state every 10 steps and at a dead end)."""
    import random

    from ocplan.search.successors import NaiveSuccessors

    rng = random.Random(seed)
    applicable = NaiveSuccessors(task)
    state, steps = task.init, 0
    while True:
        yield state
        steps += 1
        ops = applicable(state)
        state = task.apply(state, rng.choice(ops)) if ops and steps % 10 else task.init


def lmcut_seconds_per_state(task: GroundTask, h=None, samples: int = LMCUT_SAMPLE_STATES,
                            budget_s: float = LMCUT_SAMPLE_SECONDS, seed: int = 0) -> float:
    """Seconds per call of ``h`` (the task's LM-cut unless given), measured on
    ``sampled_states`` (at most ``samples`` calls or ``budget_s``)."""
    if h is None:
        h = make_heuristic("lmcut", task)
    calls = 0
    t0 = time.perf_counter()
    for state in sampled_states(task, seed):
        if calls >= samples or (calls >= 2 and time.perf_counter() - t0 >= budget_s):
            break
        h(state)
        calls += 1
    return (time.perf_counter() - t0) / calls


def lmcut_gain(task: GroundTask, lmcut, cheap, samples: int = LMCUT_GAIN_STATES,
               seed: int = 0) -> float:
    """How much more LM-cut says than the ``cheap`` heuristic: the mean of
    h_LM-cut - h_cheap over the first ``samples`` of ``sampled_states``
    (dead ends left out)."""
    gains = []
    for _, state in zip(range(samples), sampled_states(task, seed)):
        a, b = lmcut(state), cheap(state)
        if a != INF and b != INF:
            gains.append(a - b)
    return sum(gains) / len(gains) if gains else 0.0


def expected_lmcut_cut(first: SearchResult, gain: float) -> float | None:
    """By what factor LM-cut should cut the expansions of the capped cheap
    search ``first``: its expansions grow by a factor b per unit of f (from
    its initial h to the f it had reached, ``f_reached``), and a heuristic
    saying ``gain`` more everywhere would spare about b ** gain of them.
    None when the search did not get past its first f."""
    f0 = first.stats.extra.get("initial_h", 0)  # breadth-first and uniform-cost: g only
    f1 = first.stats.extra.get("f_reached")
    if f1 is None or not f1 > f0 or first.stats.expanded < 2:
        return None
    growth = first.stats.expanded ** (1.0 / (f1 - f0))
    return growth ** max(gain, 0.0)


# --------------------------------------------------------------------------- anytime

def _improvement_schedule():
    """(name, greedy, weight) of the iterations after the first: lazy greedy,
    then lazy weighted A* with weights 5, 3, 2, 1, and weight 1 again while it
    finds plans."""
    yield "lazy_gbfs", True, None
    for w in IMPROVE_WEIGHTS:
        yield f"lazy_wastar w={w}", False, w
    while True:
        yield f"lazy_wastar w={IMPROVE_WEIGHTS[-1]}", False, IMPROVE_WEIGHTS[-1]


def solve_anytime(task: GroundTask, time_limit: float | None = None,
                  memory_limit_mb: float | None = None,
                  progress: ProgressCallback | None = None,
                  ff_phase_states: int = FF_PHASE_STATES,
                  improve_states: int | None = None) -> SearchResult:
    """The default on tasks with action costs (see the module): the unit-cost
    default first, then searches with the real costs that must beat the best
    plan so far.  The best plan is returned, ``config["iteration"]`` says
    which iteration found it (1-based) and ``stats.extra["iterations"]`` what
    each did.  ``improve_states``: the states the improving iterations may
    store together (default: no cap with a time limit, else see
    ``IMPROVE_MIN_STATES``)."""
    from ocplan.search.anytime import bounded_lazy_search, cost_view
    from ocplan.search.heuristics.relaxation import HFFHeuristic
    from ocplan.search.successors import SuccessorGenerator
    from ocplan.timelimit import OutOfMemoryLimit, OutOfTime

    start = time.perf_counter()
    successors = SuccessorGenerator(task)
    view = cost_view(task, FIRST_COST_VIEW)
    if FIRST_SEARCH == "lama":
        first = run_search(view, "lama", None, None, None, time_limit, memory_limit_mb,
                           progress, DEFAULT_PROGRESS_INTERVAL, None)
        first_name = f"lama hff+lmcount costs={FIRST_COST_VIEW}"
    else:
        first = _lazy_default(view, time_limit, memory_limit_mb, progress, ff_phase_states,
                              successors)
        first_name = f"lazy_gbfs hff costs={FIRST_COST_VIEW} ({first.config.get('phase')})"
    seconds = time.perf_counter() - start
    if first.plan is None:
        first.stats.extra["iterations"] = [_iteration(1, first_name, first, None, seconds)]
        first.config["iteration"] = None
        return first
    best = _recost(task, first.plan)
    found_in = 1
    iterations = [_iteration(1, first_name, first, best, seconds)]
    totals = [first.stats.expanded, first.stats.generated, first.stats.evaluated]
    stop = "schedule"
    status = Status.SOLVED
    if time_limit is not None:
        reserve = min(ANYTIME_RESERVE_S, ANYTIME_RESERVE_SHARE * time_limit)
        until = start + time_limit - reserve
        states_left = improve_states
    else:  # no limit given: a budget of states and one of time, whichever ends first
        until = time.perf_counter() + min(IMPROVE_MAX_S, max(IMPROVE_MIN_S, seconds))
        states_left = improve_states if improve_states is not None else max(
            IMPROVE_MIN_STATES, IMPROVE_STATES_FACTOR * first.stats.evaluated)
    try:
        heuristic = HFFHeuristic(cost_view(task, IMPROVE_COST_VIEW))
        for n, (name, greedy, weight) in enumerate(_improvement_schedule(), 2):
            left = None if until is None else until - time.perf_counter()
            if left is not None and left <= 0:
                stop = "time limit"
                break
            if states_left is not None and states_left <= 0:
                stop = "state budget"
                break
            t = time.perf_counter()
            r = bounded_lazy_search(task, heuristic,
                                    Budget(left, memory_limit_mb, progress,
                                           max_states=states_left),
                                    weight=weight or 1, greedy=greedy, bound=best.cost,
                                    successors=successors)
            took = time.perf_counter() - t
            for i, c in enumerate((r.stats.expanded, r.stats.generated, r.stats.evaluated)):
                totals[i] += c
            if states_left is not None:
                states_left -= r.stats.extra.get("states", 0)
            plan = None if r.plan is None else _recost(task, r.plan)
            iterations.append(_iteration(n, name, r, plan, took))
            if plan is not None:
                if plan.cost < best.cost:
                    best, found_in = plan, n
                continue
            if r.status is Status.UNSOLVABLE:  # nothing cheaper exists: best is optimal
                status, stop = Status.SOLVED_OPTIMALLY, "proven optimal"
            else:
                stop = {Status.TIMEOUT: "time limit", Status.STATE_LIMIT: "state budget",
                        Status.MEMOUT: "memory limit"}.get(r.status, r.status.value)
            break
    except OutOfTime:  # the caller's backstop timer (ocplan.api): keep the best plan
        stop = "time limit"
    except (OutOfMemoryLimit, MemoryError):  # that timer, or the hard cap (ocplan.timelimit)
        stop = "memory limit"
    stats = SearchStats(*totals, search_seconds=time.perf_counter() - start,
                        extra=dict(first.stats.extra))
    stats.extra["iterations"] = iterations
    stats.extra["anytime_stop"] = stop
    config = {"search": "anytime", "heuristic": "hff", "preferred": True,
              "time_limit": time_limit, "memory_limit_mb": memory_limit_mb,
              "phase": iterations[found_in - 1]["config"], "iteration": found_in}
    return SearchResult(status, best, stats, config)


def _recost(task: GroundTask, plan):
    """A plan found on a cost view, with its cost on ``task`` (steps unchanged),
    shortened by action elimination with the real costs (``ocplan.search.postprocess``)."""
    from ocplan.search.anytime import operator_ids
    from ocplan.search.postprocess import eliminate_actions
    from ocplan.search.result import Plan

    ops = operator_ids(task, plan)
    plan = Plan(steps=plan.steps, cost=sum(task.cost[o] for o in ops))
    return eliminate_actions(task, plan)


def _iteration(n: int, name: str, result: SearchResult, plan, seconds: float) -> dict:
    return {"iteration": n, "config": name, "status": result.status.value,
            "cost": None if plan is None else plan.cost,
            "length": None if plan is None else len(plan),
            "seconds": round(seconds, 6), "expanded": result.stats.expanded,
            "evaluated": result.stats.evaluated}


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
    ``<first>_phase_seconds`` stay as the README and scripts read them.
    Either may itself be merged phases: their lists are joined."""
    assert second.status is not Status.STATE_LIMIT, "a phase without a cap hit one"
    stats, done = second.stats, first.stats
    earlier = done.extra.get("phases")
    if earlier is None:
        earlier = [_phase(first_name, done, first_seconds)]
        stats.extra[f"{first_name}_phase_expanded"] = done.expanded
        stats.extra[f"{first_name}_phase_seconds"] = round(first_seconds, 6)
    else:
        for key, value in done.extra.items():
            if key.endswith(("_phase_expanded", "_phase_seconds")):
                stats.extra.setdefault(key, value)
        first_name = first.config.get("phase", first_name)
    later = stats.extra.get("phases") or [_phase(second_name, stats, stats.search_seconds)]
    stats.extra["phases"] = [*earlier, *later]
    stats.expanded += done.expanded
    stats.generated += done.generated
    stats.evaluated += done.evaluated
    stats.search_seconds += first_seconds
    second.config["phase"] = f"{second_name} after {first_name}"
    return second


def _remaining(time_limit: float | None, start: float) -> float | None:
    return None if time_limit is None else max(0.0, time_limit - (time.perf_counter() - start))
