"""Brute-force references for search tests: exhaustive Dijkstra on the naive
semantics of GroundTask (applicable/apply/is_goal), sharing no code with
ocplan.search."""
from __future__ import annotations

import heapq

from ocplan.task.strips import GroundTask


def optimal_cost(task: GroundTask, start: int | None = None) -> int | None:
    """The optimal plan cost from ``start`` (default: init), None if unsolvable."""
    s0 = task.init if start is None else start
    dist = {s0: 0}
    heap = [(0, s0)]
    while heap:
        d, s = heapq.heappop(heap)
        if d > dist[s]:
            continue
        if task.is_goal(s):
            return d
        for o in range(len(task.operators)):
            if task.applicable(s, o):
                t = task.apply(s, o)
                nd = d + task.operators[o].cost
                if nd < dist.get(t, nd + 1):
                    dist[t] = nd
                    heapq.heappush(heap, (nd, t))
    return None


def reachable_states(task: GroundTask) -> list[int]:
    seen = {task.init}
    stack = [task.init]
    while stack:
        s = stack.pop()
        for o in range(len(task.operators)):
            if task.applicable(s, o):
                t = task.apply(s, o)
                if t not in seen:
                    seen.add(t)
                    stack.append(t)
    return sorted(seen)


def replay(task: GroundTask, plan) -> bool:
    """Apply a lifted plan by looking steps up by (name, args): valid and reaching the goal."""
    by_step = {}
    for i, op in enumerate(task.operators):
        by_step.setdefault((op.name, op.args), []).append(i)
    s = task.init
    for step in plan.steps:
        cands = [o for o in by_step.get((step.action, step.args), ()) if task.applicable(s, o)]
        if not cands:
            return False
        s = task.apply(s, cands[0])
    return task.is_goal(s)
