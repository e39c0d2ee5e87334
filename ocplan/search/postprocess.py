"""Plan post-processing: greedy action elimination (Nakhost and Müller, 2010).

Greedy searches often return plans with detours: a block put down and picked
up again, a pick followed by a place back where it was.  Action elimination
tries to drop each step; the steps that the removal makes inapplicable are
dropped too; if the rest still reaches the goal, the shorter plan is kept.
The result is never longer or costlier than the input and is always valid
(every kept step is checked against the state it is applied in).

Then plan neighbourhood graph search (Nakhost and Müller, 2010): the states
within ``depth`` steps of the plan's states form a graph, and the cheapest
path from the initial state to a goal state in it replaces the plan when it is
cheaper; depths 1, 2, ... while each depth improves the plan and the graph
stays under a node budget (counted in states, so the result never depends on
the machine's speed).  This finds what elimination cannot: a detour replaced
by different steps.
"""
from __future__ import annotations

from heapq import heappop, heappush

from ocplan.search.result import Plan, PlanStep
from ocplan.search.successors import indexed_applicable
from ocplan.task.strips import GroundTask


def _operator_ids(task: GroundTask, plan: Plan) -> list[int] | None:
    index = {(op.name, op.args): i for i, op in enumerate(task.operators)}
    ids = [index.get((s.action, s.args)) for s in plan.steps]
    return None if None in ids else ids  # type: ignore[return-value]


def _try_without(task: GroundTask, ops: list[int], skip: int) -> list[int] | None:
    """The plan without ``ops[skip]`` and the steps that become inapplicable,
    or None when that plan no longer reaches the goal."""
    pre, neg, add, dele = task.pre_mask, task.neg_mask, task.add_mask, task.del_mask
    state = task.init
    kept = []
    for i, o in enumerate(ops):
        if i == skip:
            continue
        pm = pre[o]
        if (state & pm) != pm or (state & neg[o]):
            continue
        state = (state & ~dele[o]) | add[o]
        kept.append(o)
    return kept if task.is_goal(state) else None


# States per neighbourhood graph: on the paper's problems a larger graph found
# no shorter plans, only took longer.
NEIGHBOURHOOD_NODES = 1000
NEIGHBOURHOOD_MAX_DEPTH = 4  # deepest neighbourhood tried (each depth must improve the plan)


def eliminate_actions(task: GroundTask, plan: Plan, neighbourhood: bool = True,
                      max_nodes: int = NEIGHBOURHOOD_NODES) -> Plan:
    """Greedy action elimination, then (``neighbourhood=True``) plan
    neighbourhood graph search, then elimination again when that helped."""
    if task.is_adl:
        # Several operators of an ADL task can share a name and arguments (split
        # disjunctions, existential witnesses): the steps do not name them.  So
        # everything below is STRIPS only (plain mask updates, no finish_step).
        return plan
    ops = _operator_ids(task, plan)
    if ops is None:
        return plan
    ops = _eliminate(task, ops)
    if neighbourhood and ops:
        better = improve_by_neighbourhood(task, ops, max_nodes)
        if better is not ops:
            ops = _eliminate(task, better)
    steps = tuple(PlanStep(task.operators[o].name, task.operators[o].args) for o in ops)
    return Plan(steps, _plan_cost(task, ops))


def _plan_cost(task: GroundTask, ops: list[int]) -> int:
    cost = task.cost
    return sum(cost[o] for o in ops)


def improve_by_neighbourhood(task: GroundTask, ops: list[int],
                             max_nodes: int = NEIGHBOURHOOD_NODES) -> list[int]:
    """Plan neighbourhood graph search at depths 1, 2, ... (``ops`` valid):
    returns a cheaper valid plan, or ``ops`` itself (the same object)."""
    best = ops
    best_cost = _plan_cost(task, ops)
    applicable = indexed_applicable(task)  # no tree to compile for a few thousand states
    known: dict[int, list[int]] = {}  # state -> its applicable operators, kept across
    # depths: the plans of successive depths share most states
    for depth in range(1, NEIGHBOURHOOD_MAX_DEPTH + 1):
        path, complete = _neighbourhood_shortest(task, applicable, known, best, depth,
                                                 max_nodes, best_cost)
        if path is not None and _plan_cost(task, path) < best_cost:
            best, best_cost = path, _plan_cost(task, path)
        else:
            break  # no gain at this depth: stop (keeps the default fast)
        if not complete:
            break  # the node budget cut this depth: deeper ones would be cut too
    return best


def _neighbourhood_shortest(task: GroundTask, applicable, known: dict, ops: list[int],
                            depth: int, max_nodes: int, bound: float = float("inf")
                            ) -> tuple[list[int] | None, bool]:
    """Cheapest path from init to a goal inside the states within ``depth``
    steps of the plan's states, if one costs less than ``bound``; and whether
    the layers were built in full.  ``known`` caches states' applicable
    operators (successors are recomputed: cheaper than keeping them)."""
    keep = [~d for d in task.del_mask]
    add, cost = task.add_mask, task.cost

    def ops_of(u: int) -> list[int]:
        found = known.get(u)
        if found is None:
            found = known[u] = applicable(u)
        return found

    s = task.init
    nodes = {s}
    frontier = [s]
    for o in ops:
        s = (s & keep[o]) | add[o]
        if s not in nodes:
            nodes.add(s)
            frontier.append(s)
    complete = True
    for _ in range(depth):
        layer = []
        for u in frontier:
            for o in ops_of(u):
                t = (u & keep[o]) | add[o]
                if t not in nodes:
                    if len(nodes) >= max_nodes:
                        complete = False
                        continue
                    nodes.add(t)
                    layer.append(t)
        frontier = layer
    # Dijkstra over the graph (the last layer's states expanded on demand); ties
    # broken by insertion order, so the result is deterministic.
    gm, gn = task.goal_mask, task.goal_neg_mask
    dist = {task.init: 0}
    back: dict[int, tuple[int, int]] = {}
    heap = [(0, 0, task.init)]
    counter = 1
    while heap:
        d, _, u = heappop(heap)
        if d > dist[u]:
            continue
        if (u & gm) == gm and not (u & gn):
            path = []
            while u in back:
                u, o = back[u]
                path.append(o)
            path.reverse()
            return path, complete
        for o in ops_of(u):
            t = (u & keep[o]) | add[o]
            if t in nodes:
                nd = d + cost[o]
                if nd < bound and nd < dist.get(t, nd + 1):
                    dist[t] = nd
                    back[t] = (u, o)
                    heappush(heap, (nd, counter, t))
                    counter += 1
    return None, complete


def _eliminate(task: GroundTask, ops: list[int]) -> list[int]:
    """Greedy action elimination until no single removal helps."""
    improved = True
    while improved:
        improved = False
        i = 0
        while i < len(ops):
            shorter = _try_without(task, ops, i)
            if shorter is not None and _plan_cost(task, shorter) <= _plan_cost(task, ops):
                ops = shorter
                improved = True
            else:
                i += 1
    return ops
