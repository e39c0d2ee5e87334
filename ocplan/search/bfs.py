"""Blind searches: breadth-first and uniform-cost, with minimal loops.

Breadth-first search needs no queue of its own: states are registered in
generation order, so the registry's state list *is* the FIFO queue, and the
goal test happens at generation.  It is optimal when all operators cost the
same positive amount.  Uniform-cost search keeps ``g << 40 | id`` ints in a
heap (no tuples) and tests the goal at expansion, so it is optimal for any
non-negative costs.
"""
from __future__ import annotations

from heapq import heappop, heappush

from ocplan.search.budget import CHECK_MASK, Budget, exhausted_status, finish
from ocplan.search.result import SearchResult, Status
from ocplan.search.space import SID_BITS, SID_MASK, StateRegistry, loop_tables
from ocplan.search.successors import SuccessorGenerator
from ocplan.task.strips import GroundTask


def uniform_costs(task: GroundTask) -> bool:
    """True when every operator has the same positive cost (BFS is then optimal)."""
    costs = set(task.cost)
    return len(costs) <= 1 and all(c > 0 for c in costs)


def breadth_first_search(task: GroundTask, budget: Budget,
                         successors: SuccessorGenerator | None = None) -> SearchResult:
    succ = (successors or SuccessorGenerator(task)).function
    keep, step, adds, _, gm, gn = loop_tables(task)
    optimal = Status.SOLVED_OPTIMALLY if uniform_costs(task) else Status.SOLVED
    reg = StateRegistry(task.init)
    index, states, parent, via = reg.index, reg.states, reg.parent, reg.via
    index_get, push_state, push_parent, push_via = (
        index.get, states.append, parent.append, via.append)
    init = task.init
    if (init & gm) == gm and not (init & gn):
        return finish(task, budget, optimal, [], 0, 0, 0, 1)
    generated = 0
    sid = 0
    n = 1
    check = budget.check
    while sid < n:
        s = states[sid]
        ops = succ(s)
        generated += len(ops)
        for o in ops:
            t = (s & keep[o]) | adds[o]
            if step is not None:  # conditional effects, axioms (ocplan.task.strips)
                t = step(s, o, t)
            if index_get(t) is None:
                index[t] = n
                push_state(t)
                push_parent(sid)
                push_via(o)
                n += 1
                if (t & gm) == gm and not (t & gn):
                    return finish(task, budget, optimal, reg.operator_path(n - 1),
                                  sid + 1, generated, 0, n)
        sid += 1
        if not sid & CHECK_MASK:
            limit = check(sid, generated, 0, n)
            if limit is not None:  # f_reached: the depth of the state just expanded
                return finish(task, budget, limit, None, sid, generated, 0, n,
                              f_reached=len(reg.operator_path(sid - 1)))
    return finish(task, budget, exhausted_status(0), None, sid, generated, 0, n)


def uniform_cost_search(task: GroundTask, budget: Budget,
                        successors: SuccessorGenerator | None = None) -> SearchResult:
    succ = (successors or SuccessorGenerator(task)).function
    keep, step, adds, cost, gm, gn = loop_tables(task)
    reg = StateRegistry(task.init)
    index, states, g, parent, via, index_get = reg.tables()
    open_list = [0]  # key of the root: g = 0, id = 0
    expanded = generated = 0
    check = budget.check
    while open_list:
        key = heappop(open_list)
        sid = key & SID_MASK
        gs = key >> SID_BITS
        if gs != g[sid]:
            continue  # a cheaper path to this state was found after this push
        s = states[sid]
        if (s & gm) == gm and not (s & gn):
            return finish(task, budget, Status.SOLVED_OPTIMALLY, reg.operator_path(sid),
                          expanded, generated, 0, len(states))
        expanded += 1
        if not expanded & CHECK_MASK:
            limit = check(expanded, generated, 0, len(states))
            if limit is not None:
                return finish(task, budget, limit, None, expanded, generated, 0, len(states),
                              f_reached=gs)
        ops = succ(s)
        generated += len(ops)
        for o in ops:
            t = (s & keep[o]) | adds[o]
            if step is not None:  # conditional effects, axioms (ocplan.task.strips)
                t = step(s, o, t)
            ng = gs + cost[o]
            tid = index_get(t)
            if tid is None:
                tid = len(states)
                index[t] = tid
                states.append(t)
                g.append(ng)
                parent.append(sid)
                via.append(o)
                heappush(open_list, (ng << SID_BITS) | tid)
            elif ng < g[tid]:
                g[tid] = ng
                parent[tid] = sid
                via[tid] = o
                heappush(open_list, (ng << SID_BITS) | tid)
    return finish(task, budget, exhausted_status(0), None, expanded, generated, 0, len(states))
