"""What ``ocplan solve`` does once its options are read: solve, print, exit code.

No click here: both ways of reading the options call ``run_solve`` (the click
command in ``ocplan.cli``, and the quick parser of ``ocplan.entry``, which
spares a plain ``ocplan solve`` the 25 ms of importing click).  Guarded runs
(``guarded``) turn every user error into one line on stderr and its exit code.
"""
from __future__ import annotations

import os
import sys
import time

from ocplan import exitcodes
from ocplan.errors import InputError, OcplanError, shorten

#: True in the console script's own process (``ocplan.entry``), which ends
#: with the answer, whichever way the options were read: there a stage stopped
#: at its limit is kept rather than freed (``api.KEEP_STOPPED_STAGE``), and
#: ``--memory-limit`` also sets a hard cap for the solve
#: (``timelimit.cap_process_memory``).  A library caller's process gets neither.
OWN_PROCESS = False

_NO_PLAN = {
    "unsolvable": "proven unsolvable (the reachable state space holds no goal state)",
    "unsolved": "search ended without a plan (unsolvability not proven)",
    "timeout": "time limit reached",
    "memout": "memory limit reached",
}


def usage_problem(physics: bool, do_validate: bool, weight: float | None, optimal: bool,
                  **_ignored) -> str | None:
    """The usage error in a combination of solve options, or None."""
    if physics and not do_validate:
        return "--physics needs --validate"
    if weight is not None and weight < 1:
        return "--weight must be at least 1"
    if optimal and weight not in (None, 1):
        return "--optimal cannot be combined with --weight (weighted A* is not optimal)"
    return None


class _Progress:
    """A one-line progress display on stderr, only when stderr is a terminal and
    the search has run for more than a second."""

    def __init__(self, enabled: bool):
        self.enabled = enabled and sys.stderr.isatty()
        self.start = time.perf_counter()
        self.shown = False

    def __call__(self, info: dict) -> None:
        if not self.enabled:
            return
        elapsed = time.perf_counter() - self.start
        if elapsed < 1.0:
            return
        parts = [f"{k} {v}" for k, v in info.items()]
        sys.stderr.write(f"\r[{elapsed:7.1f} s] " + ", ".join(parts) + "\033[K")
        sys.stderr.flush()
        self.shown = True

    def close(self) -> None:
        if self.shown:
            sys.stderr.write("\n")


def _may_overwrite_plan_file(path: str) -> bool:
    """An existing file is replaced only if it is itself a plan (checked before solving)."""
    from ocplan.pddl.plans import read_plan_file

    if not os.path.exists(path):
        return False
    try:
        read_plan_file(path)
    except OcplanError:
        raise InputError("exists and is not a plan file: not overwritten", source=path) from None
    return True


def run_solve(problem: str, domain: str | None, search: str | None, heuristic: str | None,
              optimal: bool, weight: float | None, time_limit: float | None,
              memory_limit: float | None, plan_file: str | None, as_json: bool,
              do_validate: bool, physics: bool, raw_plan: bool, quiet: bool) -> int:
    """Solve, print the plan (stdout) and statistics (stderr); returns the exit code.
    The caller has checked the options with ``usage_problem``."""
    from ocplan import api
    from ocplan.timelimit import process_memory_capped

    overwrite = _may_overwrite_plan_file(plan_file) if plan_file else False
    progress = _Progress(not quiet and not as_json)
    if OWN_PROCESS:
        api.KEEP_STOPPED_STAGE = True
    try:
        with process_memory_capped(memory_limit if OWN_PROCESS else None):
            result = api.solve(problem, domain, search=search, heuristic=heuristic,
                               optimal=optimal, weight=weight, time_limit=time_limit,
                               memory_limit_mb=memory_limit, progress=progress,
                               eliminate=not raw_plan)
    finally:
        progress.close()
    if result.warnings and not quiet:
        sys.stderr.write("".join(w + "\n" for w in result.warnings))
    verdict = None
    if do_validate and result.plan is not None:
        from ocplan.validate import validate_solution

        verdict = validate_solution(result, physics=physics)
    if plan_file and result.plan is not None:
        from ocplan.pddl.plans import write_plan_file

        write_plan_file(plan_file, result.plan.steps, result.cost, result.unit_cost,
                        result.domain_file, result.problem_file, overwrite=overwrite)

    code = exitcodes.STATUS_EXIT[result.status.value]
    if verdict is not None and not verdict.valid:
        code = exitcodes.PLAN_INVALID
    out = sys.stdout
    if as_json:
        import json

        data = result.to_json()
        if verdict is not None:
            data["validation"] = verdict.to_json()
        out.write(json.dumps(data) + "\n")
        out.flush()  # a closed pipe shows here, inside the guard, not at exit
        return code

    stats = result.statistics
    if result.plan is not None:
        from ocplan.pddl.plans import format_plan

        out.write(format_plan(result.plan.steps, result.cost, result.unit_cost))
        out.flush()
    if not quiet and stats.get("stopped_in") in ("parsing", "instantiation"):
        which = "memory" if result.status.value == "memout" else "time"
        sys.stderr.write(f"; domain: {result.domain_file}\n; no plan: {which} limit reached "
                         f"during {stats['stopped_in']}, after {stats['total_s']:.3f} s\n")
    elif not quiet:
        lines = [f"; domain: {result.domain_file}",
                 "; configuration: " + " + ".join(
                     str(v) if k in ("search", "heuristic") else f"{k}={v}"
                     for k, v in result.config.items() if v is not None),
                 f"; instantiation: {stats['instantiate_s']:.3f} s, {stats['facts']} facts, "
                 f"{stats['operators']} operators (parsing {stats['parse_s']:.3f} s)",
                 f"; search: {stats['search_s']:.3f} s, {stats['expanded']} expanded, "
                 f"{stats['generated']} generated, {stats['evaluated']} evaluated"]
        iterations = stats.get("iterations")
        if iterations:
            costs = ", ".join(f"{it['cost']}" if it["cost"] is not None else it["status"]
                              for it in iterations)
            lines.append(f"; anytime: {len(iterations)} iteration(s) (costs {costs}), best from "
                         f"iteration {result.config.get('iteration')}, stopped: "
                         f"{stats.get('anytime_stop', 'first iteration found no plan')}")
        if result.plan is not None:
            kind = "optimal" if result.optimal else "not proven optimal"
            raw = stats.get("plan_length_before_elimination")
            shortened = f", {raw} before post-processing" if raw else ""
            lines.append(f"; plan: {len(result.plan)} steps, cost {result.cost} ({kind}{shortened})")
        else:
            lines.append(f"; no plan: {_NO_PLAN[result.status.value]}")
        if verdict is not None:
            lines.append(verdict.summary())
        sys.stderr.write("\n".join(lines) + "\n")
    return code


def guarded(run) -> int:
    """``run()``'s exit code, or the code of the error it raised, after one line on
    stderr (never a traceback; OCPLAN_DEBUG=1 shows the traceback of a bug)."""
    try:
        return run()
    except OcplanError as e:
        _say(str(e))
        return e.exit_code
    except KeyboardInterrupt:
        _say("interrupted")
        return 130
    except BrokenPipeError:
        _quiet_stdout()
        return exitcodes.SUCCESS
    except Exception as e:  # a bug: say so in one line
        if os.environ.get("OCPLAN_DEBUG"):
            raise
        detail = shorten(" ".join(str(e).split()), 300)  # one line, however odd the bug
        _say(f"ocplan: internal error: {type(e).__name__}: {detail} "
             f"(this is a bug; rerun with OCPLAN_DEBUG=1 for details)")
        return exitcodes.INTERNAL_ERROR


def _say(line: str) -> None:
    sys.stderr.write(line + "\n")
    sys.stderr.flush()


def _quiet_stdout() -> None:
    """After a closed pipe: no second error when the interpreter flushes stdout."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
