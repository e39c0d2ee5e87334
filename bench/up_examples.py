#!/usr/bin/env python3
"""ocplan's optimal costs against Fast Downward's, both as unified-planning engines.

    /tmp/ov/bin/python bench/up_examples.py [--timeout 60] [--no-library] [--out table.md]

Every example problem of unified-planning's test package whose kind
``ocplan.up.OcplanEngine`` supports is solved by ocplan (``optimal=True``) and
by ``fast-downward-opt`` (up-fast-downward, the ``bench`` extra: A* with
LM-cut, no conditional effects; where the problem has them, unified-planning's
compilers remove quantifiers and conditional effects first, "(compiled)", and
the plan is mapped back).  Fast Downward reports SOLVED_SATISFICING on a
problem without a quality metric, its plan optimal all the same.  Both plans are checked by unified-planning's
sequential plan validator, and the cost is the validator's value of the
problem's quality metric (the plan length when there is none).  Unless
``--no-library``, the shipped problems of ``domains/`` that unified-planning's
``PDDLReader`` reads are added (larger than the examples).  Prints a Markdown
table and exits 1 if an optimal cost differs or a plan is invalid.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
LIBRARY = [("bidot", f"p0{i}") for i in range(1, 7)] + [("oc", "paper-16")]


def problems(library: bool):
    from unified_planning.test.examples import get_example_problems

    from ocplan.up import OcplanEngine

    for name, example in get_example_problems().items():
        if OcplanEngine.supports(example.problem.kind):
            yield name, example.problem
    if library:
        from unified_planning.io import PDDLReader

        for folder, stem in LIBRARY:
            domain = REPO / "domains" / folder / "domain.pddl"
            problem = REPO / "domains" / folder / f"{stem}.pddl"
            try:
                up_problem = PDDLReader().parse_problem(str(domain), str(problem))
            except Exception as e:  # noqa: BLE001 - report and go on
                print(f"skipped {folder}/{stem}: PDDLReader: {type(e).__name__}: {e}",
                      file=sys.stderr)
                continue
            if OcplanEngine.supports(up_problem.kind):
                yield f"{folder}/{stem}", up_problem
            else:
                print(f"skipped {folder}/{stem}: kind {sorted(up_problem.kind.features)}",
                      file=sys.stderr)


def run(engine: str, problem, timeout: float) -> tuple[str, object, float]:
    """(status, cost or None, seconds): the cost as unified-planning's validator measures it."""
    from unified_planning.shortcuts import OneshotPlanner, PlanValidator

    params = {"optimal": True} if engine == "ocplan" else {}
    t0 = time.perf_counter()
    with OneshotPlanner(name=engine, params=params) as planner:
        compiled = None
        if not planner.supports(problem.kind):
            compiled = compile_for(planner, problem)
        result = planner.solve(problem if compiled is None else compiled.problem,
                               timeout=timeout)
    seconds = time.perf_counter() - t0
    if result.plan is None:
        return result.status.name, None, seconds
    plan = result.plan
    if compiled is not None:
        plan = plan.replace_action_instances(compiled.map_back_action_instance)
    status = result.status.name + (" (compiled)" if compiled is not None else "")
    with PlanValidator(name="sequential_plan_validator") as validator:
        checked = validator.validate(problem, plan)
    if not checked.status:
        return "INVALID PLAN", None, seconds
    if checked.metric_evaluations:
        cost = list(checked.metric_evaluations.values())[0]
    else:
        cost = len(plan.actions)
    return status, cost, seconds


def compile_for(planner, problem):
    """Fast Downward's optimal configuration takes no conditional effects: the
    problem with quantifiers, then conditional effects compiled away by
    unified-planning (one action per combination of effect conditions; plan
    costs are kept), or None if that does not make it supported."""
    from unified_planning.engines import CompilationKind
    from unified_planning.shortcuts import Compiler

    kinds = [CompilationKind.QUANTIFIERS_REMOVING, CompilationKind.CONDITIONAL_EFFECTS_REMOVING]
    with Compiler(names=["up_quantifiers_remover", "up_conditional_effects_remover"],
                  compilation_kinds=kinds) as compiler:
        compiled = compiler.compile(problem)
    return compiled if planner.supports(compiled.problem.kind) else None


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--timeout", type=float, default=60.0)
    parser.add_argument("--no-library", action="store_true")
    parser.add_argument("--out", type=Path)
    args = parser.parse_args(argv)
    out = args.out.resolve() if args.out else None
    # Fast Downward's translator leaves output.sas in the working directory
    scratch = tempfile.TemporaryDirectory(prefix="up-examples-")
    os.chdir(scratch.name)

    from unified_planning.shortcuts import get_environment

    from ocplan.up import register

    register()  # as "ocplan" (importing ocplan.up does it too)

    get_environment().credits_stream = None
    rows = ["| problem | metric | ocplan status | ocplan cost | ocplan s "
            "| FD-opt status | FD-opt cost | FD-opt s | equal |",
            "|---|---|---|---:|---:|---|---:|---:|---|"]
    equal = differ = 0
    bad = False
    for name, problem in problems(not args.no_library):
        metric = (type(problem.quality_metrics[0]).__name__ if problem.quality_metrics
                  else "length")
        mine = run("ocplan", problem, args.timeout)
        fd = run("fast-downward-opt", problem, args.timeout)
        same = mine[1] is not None and mine[1] == fd[1]
        if mine[1] is not None and fd[1] is not None:
            equal += same
            differ += not same
        bad |= "INVALID PLAN" in (mine[0], fd[0]) or (
            mine[1] is not None and fd[1] is not None and not same)
        verdict = "yes" if same else ("**no**" if mine[1] is not None and fd[1] is not None
                                      else "n/a")
        rows.append(f"| {name} | {metric} | {mine[0]} | {mine[1]} | {mine[2]:.2f} "
                    f"| {fd[0]} | {fd[1]} | {fd[2]:.2f} | {verdict} |")
        print(rows[-1], file=sys.stderr, flush=True)
    summary = f"\n{equal + differ} problems solved by both: {equal} equal optimal costs, {differ} differ."
    table = "\n".join(rows) + "\n" + summary + "\n"
    print(table)
    if out:
        out.write_text(table)
    os.chdir(REPO)
    scratch.cleanup()
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
