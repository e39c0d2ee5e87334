"""ocplan's first plan under switched module settings, in-process: A/B tests
of search options before they become defaults.

For each problem: instantiate, then what the default runs first (the
unit-cost default on unit-cost tasks, the anytime loop's first iteration,
the lama search on unit costs, on costed ones), timed from the start of
instantiation; prints one tab-separated row per run (label, problem, status,
seconds, expansions, plan cost on the real costs), so that several runs
append to one file, and ``--summary FILE`` compares their labels against the
first one (same-problem ratios of expansions and times, coverage).
``--restarts N`` tries random restarts on the costed tasks (``restarting_lama``).
A label run more than once on a problem counts with its fastest run.

    python bench/first_plan.py --label A --out runs.tsv ../shared/benchmarks/sat/*/p0?.pddl
    python bench/first_plan.py --label N --set ocplan.search.lazy:NOVELTY=False \\
        --out runs.tsv ../shared/benchmarks/sat/*/p0?.pddl
    python bench/first_plan.py --summary runs.tsv

Expansions are the steady figure; times move with the machine's load.
Standard library and ocplan only.
"""
from __future__ import annotations

import argparse
import ast
import collections
import importlib
import statistics
import sys
import time


def apply_settings(settings: list[str]) -> None:
    """``module:NAME=value`` (a Python literal) for each setting."""
    for st in settings:
        mod, _, rest = st.partition(":")
        name, _, value = rest.partition("=")
        setattr(importlib.import_module(mod), name, ast.literal_eval(value))


def first_plan(problem: str, limit: float,
               restarts: int | None = None) -> tuple[str, float, int, int | None]:
    from ocplan import api
    from ocplan.search import policy, registry
    from ocplan.search.anytime import cost_view

    start = time.perf_counter()
    task = api.instantiate(None, problem)
    view = cost_view(task, policy.FIRST_COST_VIEW)
    if task.unit_cost:
        r, expanded = policy.solve_default(task, limit), None
    elif restarts:
        r, expanded = restarting_lama(view, start + limit, restarts)
    elif policy.FIRST_SEARCH == "lama":  # as policy.solve_anytime's first iteration
        r, expanded = registry.run_search(view, "lama", None, None, None, limit, None, None,
                                          registry.DEFAULT_PROGRESS_INTERVAL, None), None
    else:
        r, expanded = policy._lazy_default(view, limit), None
    seconds = time.perf_counter() - start
    cost = policy._recost(task, r.plan).cost if r.plan is not None else None
    return r.status.value, seconds, expanded or r.stats.expanded, cost


class _ShuffledSuccessors:
    """A successor generator whose operator order is shuffled (seeded): the
    lazy search's order among one state's successors."""

    def __init__(self, task, seed: int) -> None:
        import random

        from ocplan.search.successors import SuccessorGenerator

        inner = SuccessorGenerator(task).function
        shuffle = random.Random(seed).shuffle

        def function(state):
            ops = inner(state)
            shuffle(ops)
            return ops

        self.function = function


def restarting_lama(view, deadline: float, first_budget: int):
    """The lama search with restarts: a budget of ``first_budget`` stored
    states, doubled at each restart; the first run in the usual order, the
    later ones with each state's successors shuffled (seeds 1, 2, ...).
    Returns the last result and the expansions of all runs."""
    from ocplan.search import registry
    from ocplan.search.budget import Budget
    from ocplan.search.heuristics.relaxation import HFFHeuristic
    from ocplan.search.result import Status

    h = HFFHeuristic(view)
    budget, seed, expanded = first_budget, 0, 0
    while True:
        left = max(0.0, deadline - time.perf_counter())
        succ = _ShuffledSuccessors(view, seed) if seed else None
        r = registry._alternation(view, h, Budget(left, max_states=budget), True, succ)
        expanded += r.stats.expanded
        if r.status is not Status.STATE_LIMIT:
            return r, expanded
        budget, seed = budget * 2, seed + 1


def summary(path: str) -> None:
    rows: dict[str, dict[str, tuple]] = collections.defaultdict(dict)
    for line in open(path):
        p = line.rstrip("\n").split("\t")
        if len(p) == 6:
            row = (p[2], float(p[3]), int(p[4]), None if p[5] == "None" else int(p[5]))
            known = rows[p[0]].get(p[1])
            if known is None or row[1] < known[1]:  # repeated runs: the fastest counts
                rows[p[0]][p[1]] = row
    labels = list(rows)
    base = labels[0]
    print(f"| label | problems | solved | both solved with {base} | expansions / {base} "
          f"(median, geo. mean) | time / {base} (median, geo. mean) |")
    print("|---|---|---|---|---|---|")
    for lab in labels:
        solved = [n for n, v in rows[lab].items() if v[0] == "solved"]
        both = [n for n in solved if rows[base].get(n, ("",))[0] == "solved"]
        e = [(rows[lab][n][2] + 1) / (rows[base][n][2] + 1) for n in both]
        t = [rows[lab][n][1] / rows[base][n][1] for n in both]
        print(f"| {lab} | {len(rows[lab])} | {len(solved)} | {len(both)} | "
              f"{statistics.median(e):.3f}, {statistics.geometric_mean(e):.3f} | "
              f"{statistics.median(t):.3f}, {statistics.geometric_mean(t):.3f} |")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("problems", nargs="*")
    ap.add_argument("--label", default="run")
    ap.add_argument("--set", action="append", default=[], metavar="MODULE:NAME=VALUE")
    ap.add_argument("--limit", type=float, default=25.0, help="seconds per problem")
    ap.add_argument("--restarts", type=int, metavar="STATES",
                    help="costed tasks: the lama search with restarts, the first after "
                         "STATES stored states, then at twice as many each time")
    ap.add_argument("--out", help="append the rows to this file (default: stdout only)")
    ap.add_argument("--summary", metavar="FILE", help="compare the labels of FILE and stop")
    args = ap.parse_args(argv)
    if args.summary:
        summary(args.summary)
        return 0
    apply_settings(args.set)
    out = open(args.out, "a") if args.out else None
    for prob in args.problems:
        try:
            status, seconds, expanded, cost = first_plan(prob, args.limit, args.restarts)
        except Exception as e:  # a refused problem is a row, not the end of the run
            status, seconds, expanded, cost = f"error:{type(e).__name__}", 0.0, 0, None
        row = "\t".join([args.label, "/".join(prob.split("/")[-2:]), status, f"{seconds:.3f}",
                         str(expanded), str(cost)])
        print(row, flush=True)
        if out:
            out.write(row + "\n")
            out.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
