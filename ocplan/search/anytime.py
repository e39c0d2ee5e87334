"""The pieces of the anytime default on tasks with action costs
(``ocplan.search.policy.solve_default``): cost views of a task, and a lazy
weighted best-first search with preferred operators and a cost bound.

``cost_view(task, "one" | "plusone")``: the same task (facts, operators,
masks, ids) with every operator cost replaced by 1 or by cost + 1, without
instantiating again; plans found on a view are re-costed on the task.

``bounded_lazy_search``: as ``ocplan.search.lazy`` (a successor is evaluated
when its open-list entry is popped; a second list of preferred operators,
boosted on progress), but

* an entry's priority is ``den * g + num * h(parent)`` (weighted A* with
  weight num/den; ``greedy=True``: h(parent) alone), where g is the real
  cost of the successor and h comes from the heuristic given (built on a cost
  view by the policy);
* a successor whose g reaches ``bound`` (the cost of the best plan so far) is
  pruned, so every plan found is strictly cheaper than the bound;
* a state reached again on a cheaper path gets the cheaper g and is expanded
  again (its h is kept), so when the open lists run empty every state of g
  below the bound has been expanded: no plan cheaper than the bound exists
  (the heuristic's dead ends are true dead ends: hFF is infinite only where
  the delete relaxation reaches no goal).  The search then returns
  ``Status.UNSOLVABLE``, which the policy reads as "the bound is optimal".

Entries are single ints ``f << (SID_BITS + op_bits) | parent << op_bits |
op``: ties on f go to the older parent, then to the lower operator id.  The
successor's g is read from its parent when the entry is popped (a parent
expanded again on a cheaper path has pushed its entries again; the old ones
then reach known states and are skipped).
"""
from __future__ import annotations

from heapq import heappop, heappush

from ocplan.search.budget import CHECK_MASK, EVAL_CHECK_MASK, Budget, finish
from ocplan.search.heuristics.base import INF, Heuristic
from ocplan.search.lazy import DEFAULT_BOOST
from ocplan.search.result import SearchResult, Status
from ocplan.search.space import SID_BITS, StateRegistry, loop_tables
from ocplan.search.successors import SuccessorGenerator
from ocplan.task.strips import GroundTask

COST_VIEWS = ("one", "plusone")


def cost_view(task: GroundTask, kind: str) -> GroundTask:
    """``task`` with unit costs ("one") or every cost + 1 ("plusone"); the
    masks and ids are shared, per-task caches are not (some depend on costs).
    Made once per task and kind."""
    if kind not in COST_VIEWS:
        raise ValueError(f"unknown cost view {kind!r}")
    key = f"_cost_view_{kind}"
    view = task.__dict__.get(key)
    if view is None:
        ops = tuple(o.replace(cost=1 if kind == "one" else o.cost + 1) for o in task.operators)
        view = object.__new__(GroundTask)
        view.__dict__.update({k: v for k, v in task.__dict__.items() if not k.startswith("_")})
        view.__dict__.update(operators=ops, cost=[o.cost for o in ops],
                             unit_cost=kind == "one", symmetry=None, symmetry_info=None)
        if task.is_adl:  # its step function reads only masks, which are the same
            view.__dict__["finish_step"] = task.finish_step
        task.__dict__[key] = view
    return view


def operator_ids(task: GroundTask, plan) -> list[int]:
    """The task's operator ids of a plan's steps (names and arguments)."""
    index = task.__dict__.get("_operator_index")
    if index is None:
        index = task.__dict__["_operator_index"] = {
            (op.name, op.args): i for i, op in enumerate(task.operators)}
    return [index[(s.action, s.args)] for s in plan.steps]


def bounded_lazy_search(task: GroundTask, heuristic: Heuristic, budget: Budget,
                        weight: float = 1.0, greedy: bool = False, bound: float = INF,
                        preferred: bool = True, boost: int = DEFAULT_BOOST,
                        successors: SuccessorGenerator | None = None) -> SearchResult:
    """Lazy weighted A* (or greedy) with preferred operators, pruning g >= bound
    (see the module).  Statuses: SOLVED (a plan cheaper than ``bound``),
    UNSOLVABLE (none exists), or the budget's limit."""
    from ocplan.search.astar import weight_fraction

    num, den = (1, 0) if greedy else weight_fraction(weight)
    if heuristic.preferred_function is None:
        preferred = False
    if preferred:
        evaluate = heuristic.preferred_function
    else:
        plain = heuristic.function

        def evaluate(state, plain=plain):
            return plain(state), ()
    succ = (successors or SuccessorGenerator(task)).function
    keep, step, adds, cost, gm, gn = loop_tables(task)
    neg = task.neg_mask
    op_bits = max(1, len(task.operators).bit_length())
    op_mask = (1 << op_bits) - 1
    f_shift = SID_BITS + op_bits
    reg = StateRegistry(task.init)
    index, states, g, parent, via, index_get = reg.tables()
    init = task.init
    if (init & gm) == gm and not (init & gn):
        if bound > 0:
            return finish(task, budget, Status.SOLVED, [], 0, 0, 0, 1)
        return finish(task, budget, Status.UNSOLVABLE, None, 0, 0, 0, 1)
    cur_h, cur_pref = evaluate(init)
    h0 = best_h = cur_h
    hv = [cur_h]
    evaluated = 1
    expanded = generated = dead = reopened = pruned = 0
    if cur_h == INF:
        return finish(task, budget, Status.UNSOLVABLE, None, 0, 0, 1, 1, dead_ends=1,
                      initial_h=h0)
    regular: list[int] = []
    pref_heap: list[int] = []
    prio_regular = prio_pref = 0
    check = budget.check
    cur = 0
    while True:
        # Expand the current state: one entry per successor under g + w * h(cur).
        s = states[cur]
        expanded += 1
        if not expanded & CHECK_MASK:
            limit = check(expanded, generated, evaluated, len(states))
            if limit is not None:
                return finish(task, budget, limit, None, expanded, generated, evaluated,
                              len(states), reopened, dead_ends=dead, initial_h=h0,
                              pruned=pruned)
        gs = g[cur]
        base = num * cur_h
        head = cur << op_bits
        ops = succ(s)
        generated += len(ops)
        prefs = set(cur_pref) if cur_pref else ()
        for o in ops:
            ng = gs + cost[o]
            if ng >= bound:
                pruned += 1
                continue
            key = ((den * ng + base) << f_shift) | head | o
            heappush(regular, key)
            if o in prefs and not s & neg[o]:
                heappush(pref_heap, key)
        # Fetch the next state: pop entries until one is new or reached more cheaply.
        while True:
            if pref_heap and (prio_pref < prio_regular or not regular):
                key = heappop(pref_heap)
                prio_pref += 1
            elif regular:
                key = heappop(regular)
                prio_regular += 1
            else:
                return finish(task, budget, Status.UNSOLVABLE, None, expanded, generated,
                              evaluated, len(states), reopened, dead_ends=dead, initial_h=h0,
                              pruned=pruned)
            o = key & op_mask
            p = (key >> op_bits) & ((1 << SID_BITS) - 1)
            ng = g[p] + cost[o]
            t = (states[p] & keep[o]) | adds[o]
            if step is not None:  # conditional effects, axioms (ocplan.task.strips)
                t = step(states[p], o, t)
            tid = index_get(t)
            if tid is not None:
                if ng >= g[tid] or hv[tid] == INF:
                    continue
                g[tid] = ng  # a cheaper path: expand it again, h as before
                parent[tid] = p
                via[tid] = o
                reopened += 1
                cur_h, cur_pref = hv[tid], ()
                cur = tid
                break
            tid = len(states)
            index[t] = tid
            states.append(t)
            g.append(ng)
            parent.append(p)
            via.append(o)
            if (t & gm) == gm and not (t & gn):
                return finish(task, budget, Status.SOLVED, reg.operator_path(tid), expanded,
                              generated, evaluated, len(states), reopened, dead_ends=dead,
                              initial_h=h0, pruned=pruned)
            cur_h, cur_pref = evaluate(t)
            hv.append(cur_h)
            evaluated += 1
            if not evaluated & EVAL_CHECK_MASK:
                limit = check(expanded, generated, evaluated, len(states))
                if limit is not None:
                    return finish(task, budget, limit, None, expanded, generated, evaluated,
                                  len(states), reopened, dead_ends=dead, initial_h=h0,
                                  pruned=pruned)
            if cur_h == INF:
                dead += 1
                continue
            if cur_h < best_h:
                best_h = cur_h
                prio_pref -= boost
            cur = tid
            break
