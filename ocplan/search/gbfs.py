"""Eager greedy best-first search, optionally with preferred operators.

Every new successor is evaluated when generated and pushed as ``h << 40 | id``
(ties: the older state first); the goal test happens at generation.  States
are not reopened; a cheaper path to a known state only updates its parent
(as Fast Downward's eager search does without reopening), which keeps plan
costs lower at no search cost.

With preferred operators there is a second open list holding only states
reached by a preferred operator of their parent; the two lists alternate, and
the preferred one is boosted by ``boost`` pops whenever h improves (Fast
Downward's alternation open list).  The parent's preferred operators are
computed when it is expanded (one more heuristic call per expansion).
"""
from __future__ import annotations

from heapq import heappop, heappush

from ocplan.search.budget import CHECK_MASK, EVAL_CHECK_MASK, Budget, exhausted_status, finish
from ocplan.search.heuristics.base import INF, Heuristic
from ocplan.search.result import SearchResult, Status
from ocplan.search.space import SID_BITS, SID_MASK, StateRegistry, loop_tables
from ocplan.search.successors import SuccessorGenerator
from ocplan.task.strips import GroundTask

DEFAULT_BOOST = 1000


def greedy_best_first_search(task: GroundTask, heuristic: Heuristic, budget: Budget,
                             preferred: bool = False, boost: int = DEFAULT_BOOST,
                             successors: SuccessorGenerator | None = None) -> SearchResult:
    if preferred and heuristic.preferred_function is None:
        preferred = False
    succ = (successors or SuccessorGenerator(task)).function
    h = heuristic.function
    hpref = heuristic.preferred_function
    safe = heuristic.safe_dead_ends
    keep, step, adds, cost, gm, gn = loop_tables(task)
    reg = StateRegistry(task.init)
    index, states, g, parent, via, index_get = reg.tables()
    init = task.init
    if (init & gm) == gm and not (init & gn):
        return finish(task, budget, Status.SOLVED, [], 0, 0, 0, 1)
    h0 = h(init)
    evaluated = 1
    expanded = generated = dead = 0
    if h0 == INF:
        return finish(task, budget, exhausted_status(0 if safe else 1), None, 0, 0, 1, 1,
                      dead_ends=1, initial_h=h0)
    best_h = h0
    regular = [h0 << SID_BITS]
    pref_list: list[int] = []
    prio_regular = prio_pref = 0
    closed = bytearray(1)
    check = budget.check
    pref_ops: list[int] | tuple = ()
    while True:
        # Pick the list to pop from: the lower priority (pop count minus boosts);
        # on a tie the regular list, as in Fast Downward.
        if pref_list and (prio_pref < prio_regular or not regular):
            key = heappop(pref_list)
            prio_pref += 1
        elif regular:
            key = heappop(regular)
            prio_regular += 1
        else:
            break
        sid = key & SID_MASK
        if closed[sid]:
            continue
        closed[sid] = 1
        s = states[sid]
        gs = g[sid]
        expanded += 1
        if not expanded & CHECK_MASK:
            limit = check(expanded, generated, evaluated, len(states))
            if limit is not None:
                return finish(task, budget, limit, None, expanded, generated, evaluated,
                              len(states), dead_ends=dead, initial_h=h0)
        if preferred:
            pref_ops = hpref(s)[1]
            evaluated += 1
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
                closed.append(0)
                if (t & gm) == gm and not (t & gn):
                    return finish(task, budget, Status.SOLVED, reg.operator_path(tid), expanded,
                                  generated, evaluated, len(states), dead_ends=dead, initial_h=h0)
                ht = h(t)
                evaluated += 1
                if not evaluated & EVAL_CHECK_MASK:  # expensive heuristics: check often
                    limit = check(expanded, generated, evaluated, len(states))
                    if limit is not None:
                        return finish(task, budget, limit, None, expanded, generated, evaluated,
                                      len(states), dead_ends=dead, initial_h=h0)
                if ht == INF:
                    closed[tid] = 1
                    dead += 1
                    continue
                heappush(regular, (ht << SID_BITS) | tid)
                if preferred and o in pref_ops:
                    heappush(pref_list, (ht << SID_BITS) | tid)
                if ht < best_h:
                    best_h = ht
                    prio_pref -= boost
            elif ng < g[tid]:
                g[tid] = ng
                parent[tid] = sid
                via[tid] = o
    return finish(task, budget, exhausted_status(0 if safe else dead), None, expanded,
                  generated, evaluated, len(states), dead_ends=dead, initial_h=h0)
