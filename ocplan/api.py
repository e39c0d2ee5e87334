"""The Python API: the one place where parsing, instantiation and search are
wired together.  The CLI and the tests go through these functions.

>>> from ocplan.api import solve
>>> result = solve("domains/oc/paper-16.pddl")          # doctest: +SKIP
>>> result.status, result.cost, [str(s) for s in result.plan]   # doctest: +SKIP
"""
from __future__ import annotations

import os
import time
from collections.abc import Callable
TYPE_CHECKING = False
if TYPE_CHECKING:  # typing costs 4.5 ms at start-up; annotations only need it for checkers
    from typing import Any

from ocplan.collector import collector_paused
from ocplan.errors import InputError
from ocplan.files import check_input_file
from ocplan.library import library_domain_file
from ocplan.records import MutableRecord
from ocplan.pddl import ast, parse_domain_file, parse_problem_file, read_domain_name
from ocplan.search.result import Plan, SearchResult, SearchStats, Status

PathLike = str | os.PathLike  # a str or a pathlib.Path
# A search that has not stopped this long after its time limit (one heuristic
# call can take seconds on a big task) is interrupted.
SEARCH_GRACE_S = 0.25


class SolveResult(MutableRecord):
    """What ``solve`` returns.  ``bool(result)`` is True when a plan was found."""

    __slots__ = ("status", "plan", "domain_file", "problem_file", "config", "statistics",
                 "unit_cost", "warnings")

    def __init__(self, status: Status, plan: Plan | None, domain_file: str | None,
                 problem_file: str | None, config: dict[str, Any],
                 statistics: dict[str, Any] | None = None, unit_cost: bool = True,
                 warnings: tuple[str, ...] = ()) -> None:
        self.status = status
        self.plan = plan
        self.domain_file = domain_file
        self.problem_file = problem_file
        self.config = config
        self.statistics = {} if statistics is None else statistics
        self.unit_cost = unit_cost
        self.warnings = warnings  # "FILE:LINE:COL: warning: ..." from the front end

    def __bool__(self) -> bool:
        return self.plan is not None

    @property
    def cost(self) -> int | None:
        return None if self.plan is None else self.plan.cost

    @property
    def optimal(self) -> bool:
        return self.status is Status.SOLVED_OPTIMALLY

    def to_json(self) -> dict[str, Any]:
        return {
            "status": self.status.value,
            "plan": None if self.plan is None else [str(s) for s in self.plan.steps],
            "cost": self.cost,
            "cost_kind": "unit" if self.unit_cost else "general",
            "optimal": self.optimal,
            "domain": self.domain_file,
            "problem": self.problem_file,
            "config": self.config,
            "statistics": self.statistics,
            "warnings": list(self.warnings),
        }


# --------------------------------------------------------------------------- domain lookup

def find_domain_file(problem_file: PathLike) -> str:
    """The domain file of a problem when none is given: ``domain.pddl`` beside
    it, the IPC per-problem names, else the shipped library by the problem's
    ``:domain``.  (A str path: pathlib costs start-up time.)"""
    problem = os.fspath(problem_file)
    check_input_file(problem, "problem")  # say so before looking for its domain
    folder, base = os.path.split(problem)
    names = domain_names_beside(base)
    for name in names:
        candidate = os.path.join(folder, name)
        if os.path.isfile(candidate):
            return candidate
    wanted = read_domain_name(problem)
    found = library_domain_file(wanted) if wanted else None
    if found is not None:
        return str(found)
    raise InputError(
        f"no domain file found: looked for {', '.join(names[:-1])} and {names[-1]} beside it"
        + (f", and for domain {wanted!r} in the shipped library" if wanted else "")
        + "; pass --domain",
        source=problem)


def domain_names_beside(problem_name: str) -> list[str]:
    """The names a problem's domain file may have beside it, in the order tried:
    ``domain.pddl``, then the IPC per-problem names of its stem (``p01.pddl``:
    ``domain_p01.pddl``, ``p01-domain.pddl``, ``domain-p01.pddl``), and for a
    problem ``pNN-anything.pddl`` the same names of ``pNN`` (IPC-2004's airport
    and psr put ``p01-domain.pddl`` beside ``p01-airport1-p1.pddl``)."""
    stem = os.path.splitext(problem_name)[0]
    stems = [stem]
    prefix = stem.split("-", 1)[0]
    if prefix != stem and prefix[:1] in ("p", "P") and prefix[1:].isdigit():
        stems.append(prefix)
    names = ["domain.pddl"]
    for s in stems:
        names += [f"domain_{s}.pddl", f"{s}-domain.pddl", f"domain-{s}.pddl"]
    return [name for name in names if name != problem_name]  # never the problem itself


def files_of(domain: PathLike | ast.Domain | None, problem: PathLike | ast.Problem
             ) -> tuple[str | None, str | None]:
    """The domain and problem files ``load`` reads (None for an AST given);
    without a domain, the one found for the problem (``find_domain_file``)."""
    problem_file = None if isinstance(problem, ast.Problem) else str(problem)
    if domain is None:
        if problem_file is None:
            raise InputError("a domain is needed when the problem is given as an AST")
        domain = find_domain_file(problem_file)
    return (None if isinstance(domain, ast.Domain) else str(domain)), problem_file


def load(domain: PathLike | ast.Domain | None, problem: PathLike | ast.Problem
         ) -> tuple[ast.Domain, ast.Problem, str | None, str | None]:
    """Parse (or pass through) a domain and a problem; returns both and their files."""
    domain_file, problem_file = files_of(domain, problem)
    domain = domain if domain_file is None else domain_file
    with collector_paused():
        dom = domain if isinstance(domain, ast.Domain) else parse_domain_file(domain)
        prob = problem if isinstance(problem, ast.Problem) else parse_problem_file(problem, dom)
    return dom, prob, domain_file, problem_file


def _unit_costs_without_metric(domain: ast.Domain, problem: ast.Problem) -> ast.Domain:
    """As in Fast Downward, action costs count only under (:metric minimize (total-cost))."""
    if domain.uses_costs and problem.metric is None:
        return domain.replace(schemas=tuple(s.replace(cost=1) for s in domain.schemas),
                              uses_costs=False)
    return domain


# --------------------------------------------------------------------------- solving

def instantiate(domain: PathLike | ast.Domain | None, problem: PathLike | ast.Problem):
    """Parse if needed and instantiate: returns the ground task."""
    dom, prob, _, _ = load(domain, problem)
    with collector_paused():
        return _ground(dom, prob, symmetric=False)


def solve(problem: PathLike | ast.Problem, domain: PathLike | ast.Domain | None = None, *,
          search: str | None = None, heuristic: str | None = None, optimal: bool = False,
          weight: float | None = None, time_limit: float | None = None,
          memory_limit_mb: float | None = None,
          progress: Callable[[dict[str, Any]], None] | None = None,
          eliminate: bool = True) -> SolveResult:
    """Solve a planning problem.

    ``problem`` and ``domain`` are file paths or parsed ASTs; without ``domain``
    the domain file is looked up as ``ocplan solve`` does.  What runs is
    decided by ``ocplan.search.policy.run_configuration``: without ``search``,
    ``heuristic``, ``weight`` and ``optimal``, the default policy (lazy GBFS +
    hFF, FF's relaxed plans, then hadd supporters if the first phase stalls;
    with action costs an anytime loop that returns the best plan found
    within the time limit);
    ``optimal=True`` alone, the optimal policy (A* with symmetry reduction;
    LM-cut, or the goal bound or blind first where LM-cut is costly; hmax on
    ADL tasks); else the one search named.  The status says ``SOLVED_OPTIMALLY`` only
    when the configuration proves optimality.  A satisficing plan is shortened
    (greedy action elimination, then a shortest path through the states near
    the plan: ``ocplan.search.postprocess``) unless ``eliminate=False``.
    """
    t0 = time.perf_counter()
    from ocplan.timelimit import OutOfMemoryLimit, OutOfTime, time_limit as bounded

    def remaining() -> float | None:
        return None if time_limit is None else time_limit - (time.perf_counter() - t0)

    def limited(seconds: float | None):  # a timer for both limits (ocplan.timelimit)
        return bounded(seconds, memory_limit_mb)

    def stopped(stage: str, status: Status, t1: float, warnings: tuple[str, ...] = ()
                ) -> SolveResult:
        t2 = time.perf_counter()
        statistics = {"parse_s": round(t1 - t0, 6), "instantiate_s": round(t2 - t1, 6),
                      "search_s": 0.0, "total_s": round(t2 - t0, 6), "stopped_in": stage,
                      "peak_memory_mb": _peak_memory_mb()}
        return SolveResult(status, None, domain_file, problem_file, {}, statistics,
                           True, warnings)

    policy_optimal = optimal and search is None and heuristic is None
    domain_file, problem_file = files_of(domain, problem)
    # The collector stays paused until each timer is stopped: collecting what an
    # interrupted stage left takes long enough for the timer's repeat to fire
    # on the way out of its block (ocplan.timelimit).
    with collector_paused() as paused:
        try:
            with limited(remaining()):  # a problem file of megabytes parses for seconds
                dom, prob, _, _ = load(domain_file or domain, problem_file or problem)
        except OutOfTime as e:
            _keep_if_ending(e, paused)
            return stopped("parsing", Status.TIMEOUT, time.perf_counter())
        except (OutOfMemoryLimit, MemoryError):  # ours, or the process's (ulimit -v)
            return stopped("parsing", Status.MEMOUT, time.perf_counter())
        t1 = time.perf_counter()
        warnings = (*dom.warnings, *prob.warnings)
        try:
            with limited(remaining()):
                # Structural symmetry (orbit search) pays off for optimal search
                # only; the optimal policy builds it when it needs it (symmetric).
                task = _ground(dom, prob, symmetric=optimal and not policy_optimal)
        except OutOfTime as e:
            _keep_if_ending(e, paused)
            return stopped("instantiation", Status.TIMEOUT, t1, warnings)
        except (OutOfMemoryLimit, MemoryError):
            return stopped("instantiation", Status.MEMOUT, t1, warnings)
    from ocplan.search.policy import run_configuration
    t2 = time.perf_counter()
    counts = _CountsSoFar(progress)
    try:
        # The searches stop themselves at their budget checks; the timer is the
        # backstop when one heuristic call (or a tree compilation) outlasts the
        # time left, or a heuristic's set-up (no budget checks) the memory.
        with limited(None if time_limit is None else remaining() + SEARCH_GRACE_S):
            result = run_configuration(
                task, search, heuristic, weight, optimal,
                time_limit=None if time_limit is None else max(0.0, remaining()),
                memory_limit_mb=memory_limit_mb, progress=counts,
                symmetric=(lambda: _ground(dom, prob, symmetric=True, plain=task))
                if policy_optimal else None)
    except (OutOfTime, OutOfMemoryLimit) as e:
        status = Status.TIMEOUT if isinstance(e, OutOfTime) else Status.MEMOUT
        # What ran is known only when it returns: name what was asked for.
        asked = {"search": search or ("optimal" if optimal else "default"),
                 "heuristic": heuristic}
        result = SearchResult(status, None,
                              SearchStats(**counts.totals(), search_seconds=time.perf_counter() - t2,
                                          extra={"stopped_in": "search", "counted_until_s": counts.seconds}),
                              config=asked)
    plan = result.plan
    if eliminate:
        try:  # past the limit, the plan as found is the answer
            with limited(remaining()):
                plan = _postprocess(task, result)
        except (OutOfTime, OutOfMemoryLimit, MemoryError):
            pass
    t3 = time.perf_counter()
    statistics = {"parse_s": round(t1 - t0, 6), "instantiate_s": round(t2 - t1, 6),
                  "search_s": round(t3 - t2, 6), "total_s": round(t3 - t0, 6),
                  **_statistics(task, result)}
    if result.plan is not None and len(result.plan) != len(plan):
        statistics["plan_length_before_elimination"] = len(result.plan)
    if task.symmetry_info:
        statistics.update(task.symmetry_info)
    statistics["peak_memory_mb"] = _peak_memory_mb()
    return SolveResult(result.status, plan, domain_file, problem_file, _config(result),
                       statistics, task.unit_cost, warnings)


#: True in ``ocplan``'s own process (``ocplan.entry``), which ends right after
#: the answer: then a stage stopped at its time limit is not freed (its
#: exception's traceback holds the stage's frames and their partial data, a
#: gigabyte for a big grounding: seconds to free, and as long again for the
#: garbage collector to scan if kept), and the collector stays paused.
#: A library caller's process goes on, so it gets both back at once.
KEEP_STOPPED_STAGE = False
_STOPPED_STAGE: list = [None]


def _keep_if_ending(stopped_by: BaseException, paused: collector_paused) -> None:
    if KEEP_STOPPED_STAGE:
        _STOPPED_STAGE[0] = stopped_by
        paused.hold()


class _CountsSoFar:
    """The progress callback of ``solve``: passes each report on and keeps the
    counts, so that a search stopped by the backstop timer (which loses its own
    statistics) still reports what it did up to its last progress report.  A
    policy runs searches one after another, each counting from 0 again."""

    def __init__(self, progress: Callable[[dict[str, Any]], None] | None) -> None:
        self.progress = progress
        self.done = {"expanded": 0, "generated": 0, "evaluated": 0}  # searches that ended
        self.current = dict(self.done)
        self.seconds = 0.0  # of the last report, since solve's search began
        self._last_in_search = 0.0
        self._start = time.perf_counter()

    def __call__(self, report: dict[str, Any]) -> None:
        if report["seconds"] < self._last_in_search:  # a new search of the policy began
            for k in self.done:
                self.done[k] += self.current[k]
        self._last_in_search = report["seconds"]
        self.current = {k: report[k] for k in self.done}
        self.seconds = round(time.perf_counter() - self._start, 3)
        if self.progress is not None:
            self.progress(report)

    def totals(self) -> dict[str, int]:
        return {k: self.done[k] + self.current[k] for k in self.done}


def _ground(dom: ast.Domain, prob: ast.Problem, symmetric: bool, plain=None):
    """The ground task; ``symmetric``: closed under the problem's structural
    symmetries and carrying them (``GroundTask.symmetry``), so that orbit A*
    stays complete (``plain``: the task already instantiated without them)."""
    lifted = _unit_costs_without_metric(dom, prob)
    if symmetric:
        from ocplan.search.symmetry import symmetric_instantiate

        return symmetric_instantiate(lifted, prob, plain=plain)
    from ocplan.task.instantiate import instantiate as _instantiate

    return _instantiate(lifted, prob)


def _postprocess(task, result: SearchResult) -> Plan | None:
    """The plan, shortened unless proven optimal (``ocplan.search.postprocess``)."""
    if result.plan is None or result.status is Status.SOLVED_OPTIMALLY:
        return result.plan
    from ocplan.search.postprocess import eliminate_actions

    return eliminate_actions(task, result.plan)


def _peak_memory_mb() -> float:
    """The process's peak resident memory so far (MiB; in ``ocplan solve``,
    that of the run: Linux's VmHWM starts afresh at exec, unlike the
    ``ru_maxrss`` a parent's ``wait4`` reports)."""
    from ocplan.search.budget import peak_rss_mb

    return round(peak_rss_mb(), 1)


def _statistics(task, result: SearchResult) -> dict[str, Any]:
    """The task's size and the search's counters (and its extra figures)."""
    stats: SearchStats = result.stats
    return {
        "facts": len(task.facts),
        "operators": len(task.operators),
        **({"reachable_operators": task.stats.reachable_operators,
            "mutex_pruned_operators": task.stats.mutex_operators} if task.stats else {}),
        "expanded": stats.expanded,
        "generated": stats.generated,
        "evaluated": stats.evaluated,
        **stats.extra,
    }


def _config(result: SearchResult) -> dict[str, Any]:
    """What ran, as reported: search, heuristic, and phase, preferred and a
    weight other than 1 where they apply."""
    ran = result.config
    config = {"search": ran.get("search"), "heuristic": ran.get("heuristic")}
    for key in ("phase", "iteration", "preferred"):
        if key in ran:
            config[key] = ran[key]
    if ran.get("weight") not in (None, 1, 1.0):
        config["weight"] = ran["weight"]
    return config
