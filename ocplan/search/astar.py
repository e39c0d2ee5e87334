"""A* and weighted A* (f = g + w * h), with reopening.

Open-list entries are single ints ``f << 80 | h << 40 | (MAX - id)``: the heap
compares ints, ties on f go to the smaller h (as Fast Downward's A*: deeper
states first), then to the newer state (LIFO; in the last f layer this dives
after the newest successors: miconic p06 202 -> 112 and mprime p06 237 -> 68
expansions with LM-cut, others within 2% of FIFO).  A weight is
turned into a fraction num/den and f is scaled to ``den * g + num * h`` so it
stays an integer.  An entry is stale when its f is no longer the state's
current f (its g dropped since); stale entries are skipped when popped.
The goal test happens at expansion, so with w = 1 and an admissible heuristic
the plan is optimal, even if the heuristic is inconsistent (states reopen).
Packing assumes h < 2**40 and fewer than 2**40 states (far beyond any
task this pure-Python search can handle).
"""
from __future__ import annotations

from heapq import heappop, heappush

from ocplan.search.budget import CHECK_MASK, EVAL_CHECK_MASK, Budget, exhausted_status, finish
from ocplan.search.heuristics.base import INF, Heuristic
from ocplan.search.result import SearchResult, Status
from ocplan.search.space import SID_BITS, SID_MASK, StateRegistry, loop_tables
from ocplan.search.successors import SuccessorGenerator
from ocplan.task.strips import GroundTask

H_BITS = 40  # h sits between f and the state id (ties on f: smaller h first)
F_SHIFT = SID_BITS + H_BITS


def weight_fraction(weight: float) -> tuple[int, int]:
    """``weight`` as num/den with den <= 1000 (exact for 1, 1.5, 2.25, ...).
    Not via ``fractions``: that module imports ``decimal`` (8 ms at start-up)."""
    for den in range(1, 1001):
        num = round(weight * den)
        if abs(num - weight * den) < 1e-9 * den:
            return num, den
    return round(weight * 1000), 1000


def astar_search(task: GroundTask, heuristic: Heuristic, budget: Budget, weight: float = 1.0,
                 successors: SuccessorGenerator | None = None) -> SearchResult:
    num, den = weight_fraction(weight)
    succ = (successors or SuccessorGenerator(task)).function
    h = heuristic.function
    safe = heuristic.safe_dead_ends
    keep, step, adds, cost, gm, gn = loop_tables(task)
    optimal = (Status.SOLVED_OPTIMALLY if num == den and heuristic.admissible
               else Status.SOLVED)
    reg = StateRegistry(task.init)
    index, states, g, parent, via, index_get = reg.tables()
    h0 = h(task.init)
    hv = [h0]
    closed = bytearray(1)
    evaluated = 1
    expanded = generated = reopened = dead = 0
    initial_h = h0
    if h0 == INF:
        return finish(task, budget, exhausted_status(0 if safe else 1), None, 0, 0, 1, 1,
                      dead_ends=1, initial_h=initial_h)
    newest = SID_MASK  # entries hold newest - id: among equal f and h, newer states first
    open_list = [((num * h0) << F_SHIFT) | (h0 << SID_BITS) | newest]  # id 0
    check = budget.check
    while open_list:
        key = heappop(open_list)
        sid = newest - (key & SID_MASK)
        gs = g[sid]
        hs = hv[sid]
        if key >> F_SHIFT != den * gs + num * hs:
            continue  # stale: the state got a cheaper g after this push
        s = states[sid]
        if (s & gm) == gm and not (s & gn):
            return finish(task, budget, optimal, reg.operator_path(sid), expanded, generated,
                          evaluated, len(states), reopened, dead_ends=dead, initial_h=initial_h)
        if closed[sid]:
            reopened += 1
        closed[sid] = 1
        expanded += 1
        if not expanded & CHECK_MASK:
            limit = check(expanded, generated, evaluated, len(states))
            if limit is not None:
                return finish(task, budget, limit, None, expanded, generated, evaluated,
                              len(states), reopened, dead_ends=dead, initial_h=initial_h,
                              f_reached=gs + hs)
        ops = succ(s)
        generated += len(ops)
        for o in ops:
            t = (s & keep[o]) | adds[o]
            if step is not None:  # conditional effects, axioms (ocplan.task.strips)
                t = step(s, o, t)
            ng = gs + cost[o]
            tid = index_get(t)
            if tid is None:
                ht = h(t)
                evaluated += 1
                if not evaluated & EVAL_CHECK_MASK:  # expensive heuristics: check often
                    limit = check(expanded, generated, evaluated, len(states))
                    if limit is not None:
                        return finish(task, budget, limit, None, expanded, generated, evaluated,
                                      len(states), reopened, dead_ends=dead, initial_h=initial_h,
                                      f_reached=gs + hs)
                tid = len(states)
                index[t] = tid
                states.append(t)
                g.append(ng)
                parent.append(sid)
                via.append(o)
                hv.append(ht)
                closed.append(0)
                if ht == INF:
                    dead += 1
                    continue
                heappush(open_list,
                         ((den * ng + num * ht) << F_SHIFT) | (ht << SID_BITS) | (newest - tid))
            elif ng < g[tid]:
                ht = hv[tid]
                if ht == INF:
                    continue
                g[tid] = ng
                parent[tid] = sid
                via[tid] = o
                heappush(open_list,
                         ((den * ng + num * ht) << F_SHIFT) | (ht << SID_BITS) | (newest - tid))
    return finish(task, budget, exhausted_status(0 if safe else dead), None, expanded,
                  generated, evaluated, len(states), reopened, dead_ends=dead,
                  initial_h=initial_h)
