"""Lazy greedy best-first search with preferred operators (the default search).

As Fast Downward's ``lazy_greedy``: a successor is not evaluated when it is
generated; the open list holds (parent h, parent, operator) and a state is
built, registered and evaluated only when its entry is popped.  With preferred
operators a second list holds only the entries of preferred operators; the
lists alternate by priority (pops so far), and the preferred list is boosted by
``boost`` whenever a state with a new best h is evaluated.

Entries of one expansion share the key (parent h, parent id), so instead of one
heap item per successor the heap holds one item ``h << 40 | parent`` per
expansion, and a dict maps the parent to its remaining operators (stored
reversed, so ``list.pop()`` yields them in ascending id order).  Popping order
is exactly that of one entry per successor ordered by (h, parent, operator).

Several heuristics (LAMA's hFF and lmcount: the ``lama`` search) or a
path-dependent one (``heuristic.transition_function``, lmcount) run in
``lazy_alternation_search``: one regular list per heuristic, and with preferred
operators one preferred list per heuristic (the union of all heuristics'
preferred operators), alternated as Fast Downward's alternation open list
(lowest priority first, ties to the earlier list: the regular lists, then the
preferred ones); every heuristic is evaluated once per new state, and any new
best h boosts every preferred list.  A path-dependent heuristic is told each
parent -> child transition, by state id.  The single-heuristic loop above is
left as it is (it is the default search's).
"""
from __future__ import annotations

from heapq import heappop, heappush

from ocplan.search.budget import EVAL_CHECK_MASK, Budget, exhausted_status, finish
from ocplan.search.heuristics.base import INF, Heuristic
from ocplan.search.result import SearchResult, Status
from ocplan.search.space import SID_BITS, SID_MASK, StateRegistry, loop_tables
from ocplan.search.successors import SuccessorGenerator
from ocplan.task.strips import GroundTask

DEFAULT_BOOST = 1000
# Whether the lazy searches break ties among equal h by novelty (novelty_rank)
# when the caller does not say: on the shared IPC set the default then needs
# 5 % fewer expansions (geometric mean; visitall p06 2,473 -> 515), on the sat
# set the lama search 7 % (bench/results/first-plan-switches.md).
NOVELTY = True


def lazy_greedy_search(task: GroundTask, heuristic: Heuristic, budget: Budget,
                       preferred: bool = True, boost: int = DEFAULT_BOOST,
                       successors: SuccessorGenerator | None = None,
                       novelty: bool | None = None) -> SearchResult:
    if novelty is None:
        novelty = NOVELTY
    if getattr(heuristic, "transition_function", None) is not None:  # path-dependent
        return lazy_alternation_search(task, [heuristic], budget, preferred, boost, successors,
                                       novelty)
    if heuristic.preferred_function is None:
        preferred = False
    if preferred:
        evaluate = heuristic.preferred_function
    else:
        plain = heuristic.function

        def evaluate(state, plain=plain):
            return plain(state), ()
    succ = (successors or SuccessorGenerator(task)).function
    safe = heuristic.safe_dead_ends
    keep, step, adds, cost, gm, gn = loop_tables(task)
    neg = task.neg_mask
    reg = StateRegistry(task.init)
    index, states, g, parent, via, index_get = reg.tables()
    init = task.init
    if (init & gm) == gm and not (init & gn):
        return finish(task, budget, Status.SOLVED, [], 0, 0, 0, 1)
    cur_h, cur_pref = evaluate(init)
    h0 = best_h = cur_h
    evaluated = 1
    expanded = generated = dead = 0
    if cur_h == INF:
        return finish(task, budget, exhausted_status(0 if safe else 1), None, 0, 0, 1, 1,
                      dead_ends=1, initial_h=h0)
    regular: list[int] = []
    pending_regular: dict[int, list[int]] = {}
    pref_heap: list[int] = []
    pending_pref: dict[int, list[int]] = {}
    prio_regular = prio_pref = 0
    check = budget.check
    seen_at: dict[int, int] = {}  # novelty: per h, the facts of the states expanded with it
    cur = 0
    while True:
        # Expand the current state: queue its successors under its h.
        s = states[cur]
        expanded += 1
        ops = succ(s)
        if ops:
            generated += len(ops)
            if novelty:
                key = (novelty_rank(seen_at, cur_h, s) << SID_BITS) | cur
            else:
                key = (cur_h << SID_BITS) | cur
            ops.reverse()
            pending_regular[cur] = ops
            heappush(regular, key)
            if cur_pref:
                pops = [o for o in cur_pref if not s & neg[o]]
                if pops:
                    pops.sort(reverse=True)
                    pending_pref[cur] = pops
                    heappush(pref_heap, key)
        # Fetch the next new state: pop entries until one yields an unseen state.
        while True:
            if pref_heap and (prio_pref < prio_regular or not regular):
                heap, pending = pref_heap, pending_pref
                prio_pref += 1
            elif regular:
                heap, pending = regular, pending_regular
                prio_regular += 1
            else:
                return finish(task, budget, exhausted_status(0 if safe else dead), None,
                              expanded, generated, evaluated, len(states), dead_ends=dead,
                              initial_h=h0)
            p = heap[0] & SID_MASK
            rest = pending[p]
            o = rest.pop()
            if not rest:
                heappop(heap)
                del pending[p]
            t = (states[p] & keep[o]) | adds[o]
            if step is not None:  # conditional effects, axioms (ocplan.task.strips)
                t = step(states[p], o, t)
            if index_get(t) is not None:
                continue
            tid = len(states)
            index[t] = tid
            states.append(t)
            g.append(g[p] + cost[o])
            parent.append(p)
            via.append(o)
            if (t & gm) == gm and not (t & gn):
                return finish(task, budget, Status.SOLVED, reg.operator_path(tid), expanded,
                              generated, evaluated, len(states), dead_ends=dead, initial_h=h0)
            cur_h, cur_pref = evaluate(t)
            evaluated += 1
            if not evaluated & EVAL_CHECK_MASK:  # every evaluation, even of dead ends
                limit = check(expanded, generated, evaluated, len(states))
                if limit is not None:
                    return finish(task, budget, limit, None, expanded, generated, evaluated,
                                  len(states), dead_ends=dead, initial_h=h0)
            if cur_h == INF:
                dead += 1
                continue
            if cur_h < best_h:
                best_h = cur_h
                prio_pref -= boost
            cur = tid
            break


def novelty_rank(seen_at: dict[int, int], h: int, state: int) -> int:
    """``2h`` if ``state`` has a fact that no state expanded before with the
    same h had (novelty 1, as in Lipovetzky and Geffner's best-first width
    search), else ``2h + 1``: a tie-breaker among equal h that prefers states
    new in some fact.  Records the state's facts."""
    seen = seen_at.get(h, 0)
    seen_at[h] = seen | state
    return (h << 1) | (not state & ~seen)


def _evaluators(heuristics: list[Heuristic], preferred: bool) -> tuple[list, list]:
    """Per heuristic ``root(state, sid)`` and ``child(parent_sid, op, state,
    sid)``, both returning (h, preferred operators)."""
    roots, children = [], []
    for h in heuristics:
        trans = getattr(h, "transition_function", None)
        if trans is not None:
            roots.append(h.root_function)
            children.append(trans)
            continue
        if preferred and h.preferred_function is not None:
            fn = h.preferred_function
        else:
            plain = h.function

            def fn(state, plain=plain):
                return plain(state), ()

        roots.append(lambda state, sid, fn=fn: fn(state))
        children.append(lambda p, o, state, sid, fn=fn: fn(state))
    return roots, children


def lazy_alternation_search(task: GroundTask, heuristics: list[Heuristic], budget: Budget,
                            preferred: bool = True, boost: int = DEFAULT_BOOST,
                            successors: SuccessorGenerator | None = None,
                            novelty: bool | None = None) -> SearchResult:
    """Lazy GBFS over several heuristics in alternating open lists (see the
    module).  Statistics as ``lazy_greedy_search``'s (``initial_h``: the
    first heuristic's)."""
    if novelty is None:
        novelty = NOVELTY
    k = len(heuristics)
    roots, children = _evaluators(heuristics, preferred)
    succ = (successors or SuccessorGenerator(task)).function
    safe = all(h.safe_dead_ends for h in heuristics)
    keep, step, adds, cost, gm, gn = loop_tables(task)
    neg = task.neg_mask
    reg = StateRegistry(task.init)
    index, states, g, parent, via, index_get = reg.tables()
    init = task.init
    if (init & gm) == gm and not (init & gn):
        return finish(task, budget, Status.SOLVED, [], 0, 0, 0, 1)
    evaluated = 1
    expanded = generated = dead = 0
    cur_hs = []
    cur_pref: set[int] | list = set()
    for root in roots:
        h, pref = root(init, 0)
        cur_hs.append(h)
        if h == INF:
            break
        if pref:
            cur_pref.update(pref)
    h0 = cur_hs[0]
    if INF in cur_hs:
        return finish(task, budget, exhausted_status(0 if safe else 1), None, 0, 0, 1, 1,
                      dead_ends=1, initial_h=h0)
    best = list(cur_hs)
    n_lists = 2 * k if preferred else k
    heaps: list[list[int]] = [[] for _ in range(n_lists)]
    pendings: list[dict[int, list[int]]] = [{} for _ in range(n_lists)]
    prio = [0] * n_lists
    lists = range(n_lists)
    pref_lists = range(k, n_lists)
    check = budget.check
    seen_at: list[dict[int, int]] = [{} for _ in range(k)]  # novelty, per heuristic
    cur = 0
    while True:
        s = states[cur]
        expanded += 1
        ops = succ(s)
        if ops:
            generated += len(ops)
            ops.reverse()
            if novelty:
                keys = [(novelty_rank(seen_at[i], cur_hs[i], s) << SID_BITS) | cur
                        for i in range(k)]
            else:
                keys = [(h << SID_BITS) | cur for h in cur_hs]
            for i in range(k):
                heappush(heaps[i], keys[i])
                pendings[i][cur] = ops if i == 0 else ops[:]
            if cur_pref and preferred:
                pops = [o for o in cur_pref if not s & neg[o]]
                if pops:
                    pops.sort(reverse=True)
                    for i in pref_lists:
                        heappush(heaps[i], keys[i - k])
                        pendings[i][cur] = pops if i == k else pops[:]
        while True:
            # The list of lowest priority among the non-empty ones.
            pick = -1
            for i in lists:
                if heaps[i] and (pick < 0 or prio[i] < prio[pick]):
                    pick = i
            if pick < 0:
                return finish(task, budget, exhausted_status(0 if safe else dead), None,
                              expanded, generated, evaluated, len(states), dead_ends=dead,
                              initial_h=h0)
            prio[pick] += 1
            heap, pending = heaps[pick], pendings[pick]
            p = heap[0] & SID_MASK
            rest = pending[p]
            o = rest.pop()
            if not rest:
                heappop(heap)
                del pending[p]
            t = (states[p] & keep[o]) | adds[o]
            if step is not None:  # conditional effects, axioms (ocplan.task.strips)
                t = step(states[p], o, t)
            if index_get(t) is not None:
                continue
            tid = len(states)
            index[t] = tid
            states.append(t)
            g.append(g[p] + cost[o])
            parent.append(p)
            via.append(o)
            if (t & gm) == gm and not (t & gn):
                return finish(task, budget, Status.SOLVED, reg.operator_path(tid), expanded,
                              generated, evaluated, len(states), dead_ends=dead, initial_h=h0)
            evaluated += 1
            cur_hs = []
            cur_pref = set()
            for child in children:
                h, pref = child(p, o, t, tid)
                if h == INF:
                    break
                cur_hs.append(h)
                if pref:
                    cur_pref.update(pref)
            if not evaluated & EVAL_CHECK_MASK:  # every evaluation, even of dead ends
                limit = check(expanded, generated, evaluated, len(states))
                if limit is not None:
                    return finish(task, budget, limit, None, expanded, generated, evaluated,
                                  len(states), dead_ends=dead, initial_h=h0)
            if len(cur_hs) < k:
                dead += 1
                continue
            progress = False
            for i in range(k):
                if cur_hs[i] < best[i]:
                    best[i] = cur_hs[i]
                    progress = True
            if progress and preferred:
                for i in pref_lists:
                    prio[i] -= boost
            cur = tid
            break
