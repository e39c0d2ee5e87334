#!/usr/bin/env python3
"""What the compiled decision trees cost and save, per task: the figures
behind the rents of ``ocplan.search.rent`` (``successors.INDEX_SECONDS_PER_LITERAL``,
``layers.TREE_BUILD_SECONDS_PER_LITERAL``).

For each problem (the unit-cost view of a costed one, as the lama search's):
the compilation time of the successor tree and of the relaxed-step tree per
precondition literal, and the time per state of each way to answer (the
operator index against the successor tree; the pending lists, the operator
masks and the tree for relaxed layers) on 300 states of a seeded random walk.
The fastest of two runs counts.

    python bench/tree_rent.py ../shared/benchmarks/ipc/*/p02.pddl ../shared/benchmarks/sat/*/p02.pddl
"""
from __future__ import annotations

import argparse
import random
import time
from pathlib import Path


def walk_states(task, n: int, seed: int = 0) -> list[int]:
    from ocplan.search.successors import NaiveSuccessors

    rng, naive, s, states = random.Random(seed), NaiveSuccessors(task), task.init, []
    while len(states) < n:
        ops = naive(s)
        if not ops:
            if s == task.init:
                break
            s = task.init
            continue
        s = task.apply(s, rng.choice(ops))
        states.append(s)
    return states


def ms_per_state(fn, states: list[int]) -> float:
    best = float("inf")
    for _ in range(2):
        t = time.perf_counter()
        for s in states:
            fn(s)
        best = min(best, time.perf_counter() - t)
    return 1e3 * best / max(1, len(states))


def measure(problem: Path) -> str:
    from ocplan import api
    from ocplan.search import successors
    from ocplan.search.anytime import cost_view
    from ocplan.search.heuristics import layers
    from ocplan.search.heuristics.base import relaxed_view
    from ocplan.search.heuristics.relaxed_task import RelaxedTask

    task = api.instantiate(None, problem)
    if not task.unit_cost:
        task = cost_view(task, "one")
    states = walk_states(task, 300)
    literals = sum(len(o.pre) + len(o.pre_neg) for o in task.operators)
    index = successors.indexed_applicable(task)
    t = time.perf_counter()
    tree = successors.SuccessorGenerator(task, compile_after=0).function
    succ_build = time.perf_counter() - t
    view, _ = relaxed_view(task)
    rt = RelaxedTask(view)
    t = time.perf_counter()
    step = layers.relaxed_step_function(view, rt, compile_after=0)
    step_build = time.perf_counter() - t
    gm = view.goal_mask

    def by_tree(state):
        r = state
        while (r & gm) != gm:
            n = r | step(r)
            if n == r:
                return None
            r = n
        return r

    pending = ms_per_state(layers.relaxed_layers_function(view, rt), states)
    masks = ms_per_state(layers.operator_mask_layers_function(view, rt), states)
    treed = ms_per_state(by_tree, states)
    idx, tr = ms_per_state(index, states), ms_per_state(tree, states)
    name = f"{problem.parent.name}/{problem.stem}"
    return (f"| {name} | {literals} | {1e6 * succ_build / max(1, literals):.1f} | {idx:.4f} | "
            f"{tr:.4f} | {tr / idx:.2f} | {1e6 * step_build / max(1, sum(rt.pre_count)):.1f} | "
            f"{pending:.3f} | {masks:.3f} | {treed:.3f} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("problems", nargs="+", type=Path)
    args = ap.parse_args()
    print("| problem | literals | successor tree: us to compile per literal | "
          "index ms/state | tree ms/state | tree/index | relaxed-step tree: us per literal | "
          "layers ms/state: pending lists | operator masks | tree |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for p in args.problems:
        print(measure(p), flush=True)


if __name__ == "__main__":
    main()
