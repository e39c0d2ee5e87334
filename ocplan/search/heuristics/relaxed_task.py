"""The delete relaxation of a task as flat lists, and relaxed plans from best
supporters.

The relaxation ignores delete effects and negative conditions (negative
preconditions and negative goals).  Dropping conditions only makes the relaxed
task easier, so hmax stays admissible, and a goal that is unreachable even so
is unreachable in the real task: h = inf marks a true dead end.
"""
from __future__ import annotations

from ocplan.search.heuristics.base import make_decoder
from ocplan.task.strips import GroundTask


class RelaxedTask:
    """The delete relaxation of a task as flat lists (positive conditions only),
    built once per task: ``pre_of[f]`` (operators with f as a precondition),
    ``pre_count[o]``, ``adds[o]``, ``costs[o]``, the operators without
    preconditions, the goals; ``shift``/``fact_mask`` pack ``cost << shift |
    fact`` heap keys (the heap then compares plain ints, not tuples)."""

    def __init__(self, task: GroundTask) -> None:
        n = task.n_facts
        ops = task.operators
        self.n_facts = n
        self.pre = [tuple(sorted(set(op.pre))) for op in ops]
        self.adds = [tuple(sorted(set(op.add))) for op in ops]
        self.costs = list(task.cost)
        self.pre_count = [len(p) for p in self.pre]
        pre_of: list[list[int]] = [[] for _ in range(n)]
        for o, pre in enumerate(self.pre):
            for f in pre:
                pre_of[f].append(o)
        self.pre_of = [tuple(x) for x in pre_of]
        self.no_pre = tuple(o for o, c in enumerate(self.pre_count) if c == 0)
        self.goals = tuple(sorted(set(task.goal)))
        is_goal = [0] * n
        for f in self.goals:
            is_goal[f] = 1
        self.is_goal = is_goal
        self.shift = max(1, n.bit_length())
        self.fact_mask = (1 << self.shift) - 1
        # Bits for an operator's count of unreached preconditions (packed
        # below the sum of their costs in one int, ``ocplan.search.heuristics.dijkstra``).
        self.count_bits = max(1, max(self.pre_count, default=0).bit_length())
        self.decode = make_decoder(n)
        self.pre_mask = list(task.pre_mask)
        self.unit_cost = all(c == 1 for c in self.costs)


def extract_plan(goals, sup, pre, costs):
    """Relaxed plan from best supporters (``sup[f]``: the operator that reached
    fact f, -1 for facts of the state): (its cost, its set of operator ids)."""
    plan = set()
    seen = set(goals)
    stack = list(goals)
    pop, push, add_seen, add_plan = stack.pop, stack.append, seen.add, plan.add
    while stack:
        o = sup[pop()]
        if o < 0 or o in plan:
            continue
        add_plan(o)
        for p in pre[o]:
            if p not in seen:
                add_seen(p)
                push(p)
    h = 0
    for o in plan:
        h += costs[o]
    return h, plan


def applicable_in(plan, state: int, pre_mask: list[int]) -> list[int]:
    """The operators of ``plan`` whose positive preconditions hold in ``state``
    (the preferred operators of a relaxed plan)."""
    return [o for o in plan if (state & pre_mask[o]) == pre_mask[o]]
