"""LM-cut (Helmert and Domshlak 2009): an admissible sum of disjoint
action landmarks found as cuts in hmax justification graphs.

Negative preconditions and goals are ignored (the relaxation only loses
conditions, so every cut is still a landmark of the real task).  Two extra
facts make the graph rooted: ``I`` is a precondition of every operator without
preconditions, and a zero-cost goal operator turns the goals into one fact
``G``.  Each round:

1. hmax under the current costs, with every operator's *precondition choice*
   (a precondition of maximal hmax);
2. the goal zone: facts from which G is reached backwards through zero-cost
   operators along precondition-choice edges;
3. the cut: the part of the relaxed task reachable from the state without
   entering the goal zone (an operator applies once all its preconditions are
   reached; an operator with an effect in the zone adds nothing), and the
   operators of that part with an effect in the goal zone.  The first operator
   of any relaxed plan that reaches the zone is one of them, so the cut is a
   landmark; it is a subset of the justification-graph cut, hence the value is
   at least as high;
4. add the cut's minimum cost to h and subtract it from the cut's costs.

Stop when hmax(G) = 0.

Cost per state: the zone is small and deep, so step 3 does not explore the
whole relaxed task again each round: the first hmax exploration records a
derivation of every reachable fact (``sup``), and a round only revisits the
facts whose derivation passes through the zone, re-deriving those that have
another way (delete and re-derive; exact, and faster than a fresh forward
exploration per round except where most facts lie behind the zone).  Marking
follows per-state dependents lists (``deps[q]``: the facts whose derivation's
operator has precondition q), so it touches only the marked facts; whether an
operator applies in R is checked on its preconditions when a re-derivation
needs it, not counted for every operator next to a marked fact.
hmax is computed in full once per state (a bucket queue); after each cut it
is updated incrementally from the cut's effects: values only drop, and an
operator is re-examined only when its precondition choice drops.  Among
preconditions of equal hmax, the re-examination picks the one whose hmax
dropped least in this state's rounds (a fact not yet reached through cut
operators): choosing an already-cut fact drags the zone deeper and merges
several landmarks into one.

Static simplification, exact for LM-cut: add effects that are also
preconditions are dropped, operators left without effects are dropped,
relaxed-identical operators (same preconditions and effects) are merged,
keeping the cheapest (both would always be in the same cuts), and operators
irrelevant to the goal (not achieving a goal or a precondition of a relevant
operator) are dropped: the goal zone, the cut and the hmax values of relevant
facts never involve them.
"""
from __future__ import annotations

from heapq import heappop, heappush
from itertools import chain

from ocplan.search.heuristics.base import INF, Heuristic, make_decoder
from ocplan.task.strips import GroundTask

BUCKET_LIMIT = 1 << 16  # largest bucket array for the first hmax exploration


def relaxed_operators(task: GroundTask) -> tuple[list[tuple[int, ...]], list[tuple[int, ...]],
                                                 list[int]]:
    """Preconditions, add effects and costs of the delete relaxation after the
    exact simplifications above (no artificial facts yet), in a fixed order."""
    best: dict[tuple[tuple[int, ...], tuple[int, ...]], int] = {}
    for op in task.operators:
        pre = tuple(sorted(set(op.pre)))
        adds = tuple(sorted(set(op.add) - set(pre)))
        if not adds:
            continue  # adds nothing new in the relaxation
        key = (pre, adds)
        if key not in best or op.cost < best[key]:
            best[key] = op.cost
    # Only operators that can matter for the goal: backwards from the goals
    # through achievers and their preconditions.
    achievers: dict[int, list[tuple[tuple[int, ...], tuple[int, ...]]]] = {}
    for key in best:
        for a in key[1]:
            achievers.setdefault(a, []).append(key)
    relevant_facts = set(task.goal)
    relevant: set[tuple[tuple[int, ...], tuple[int, ...]]] = set()
    stack = list(relevant_facts)
    while stack:
        for key in achievers.get(stack.pop(), ()):
            if key not in relevant:
                relevant.add(key)
                for q in key[0]:
                    if q not in relevant_facts:
                        relevant_facts.add(q)
                        stack.append(q)
    keys = sorted(relevant)  # deterministic order
    return [k[0] for k in keys], [k[1] for k in keys], [best[k] for k in keys]


class LMCutHeuristic(Heuristic):
    name = "lmcut"
    admissible = True
    consistent = False

    def __init__(self, task: GroundTask, check_round=None) -> None:
        """``check_round`` (for tests): called after every round as
        ``check_round(pre, adds, cost, facts, status, cut, dist, pcf)`` (the
        relaxed operators with the artificial facts, the state's facts,
        ``status[f] == 1`` for the goal zone, the cut, the updated hmax values
        and precondition choices); it raises on a wrong incremental result."""
        super().__init__(task)
        if task.is_adl:
            from ocplan.errors import UnsupportedFeature

            raise UnsupportedFeature(
                "the lmcut heuristic does not handle conditional effects or derived "
                "predicates; use hmax or blind for optimal search (--optimal picks hmax)")
        self.function = _lmcut_function(task, check_round)


def _lmcut_function(task: GroundTask, check_round=None):
    n = task.n_facts
    fact_i, fact_g = n, n + 1
    n_all = n + 2
    pre, adds, costs = relaxed_operators(task)
    pre = [p or (fact_i,) for p in pre]
    goals = tuple(sorted(set(task.goal)))
    pre.append(goals or (fact_i,))
    adds.append((fact_g,))
    costs.append(0)
    n_ops = len(pre)
    pre_of: list[list[int]] = [[] for _ in range(n_all)]
    add_of: list[list[int]] = [[] for _ in range(n_all)]
    for o in range(n_ops):
        for f in pre[o]:
            pre_of[f].append(o)
        for a in adds[o]:
            add_of[a].append(o)
    shift = max(1, n_all.bit_length())
    decode = make_decoder(n)

    max_cost = max(costs, default=0)
    # hmax values stay below n_all * max_cost + 1 (costs only decrease):
    # a bucket queue when that is small, else a heap of cost << shift | fact.
    n_buckets = n_all * max_cost + 2
    use_buckets = n_buckets <= BUCKET_LIMIT
    buckets: list[list[int]] = [[] for _ in range(n_buckets if use_buckets else 0)]

    def lmcut(state, decode=decode, fact_i=fact_i, fact_g=fact_g,
              inf_dist=[INF] * n_all, minus=[-1] * n_ops, minus_f=[-1] * n_all,
              zero_ops=[0] * n_ops,
              zeros=[0] * n_all, pre_count=[len(p) for p in pre],
              pre_of=tuple(tuple(x) for x in pre_of), add_of=tuple(tuple(x) for x in add_of),
              adds=tuple(adds), base_costs=costs, shift=shift, fmask=(1 << shift) - 1,
              heappush=heappush, heappop=heappop, bk=buckets, use_buckets=use_buckets,
              pre=tuple(pre), check_round=check_round, chain=chain, n_all=n_all,
              empty_f=range(n_all),
              pre_rest=tuple(tuple((o, tuple(q for q in pre[o] if q != f)) for o in ops)
                             for f, ops in enumerate(pre_of))):
        facts = decode(state)
        facts.append(fact_i)  # the largest id: the list stays sorted
        cost = base_costs[:]
        # 1. hmax under the original costs.  An operator is triggered when its
        # last precondition is reached; that one has the largest hmax
        # (Dijkstra order), so it is the precondition choice.
        dist = inf_dist[:]
        left = pre_count[:]
        pcf = minus[:]
        sup = minus_f[:]  # the operator that set a fact's first hmax value
        for f in facts:
            dist[f] = 0
        if use_buckets:
            bk[0] += facts
            c = top = 0
            while c <= top:
                for f in bk[c]:
                    if dist[f] < c:
                        continue  # stale
                    for o in pre_of[f]:
                        k = left[o] - 1
                        left[o] = k
                        if not k:
                            pcf[o] = f
                            oc = c + cost[o]
                            for a in adds[o]:
                                if oc < dist[a]:
                                    dist[a] = oc
                                    sup[a] = o
                                    bk[oc].append(a)
                                    if oc > top:
                                        top = oc
                bk[c].clear()
                c += 1
        else:
            heap = facts[:]  # ascending ids with cost 0: already a heap
            while heap:
                key = heappop(heap)
                f = key & fmask
                c = key >> shift
                if c > dist[f]:
                    continue
                for o in pre_of[f]:
                    k = left[o] - 1
                    left[o] = k
                    if not k:
                        pcf[o] = f
                        oc = c + cost[o]
                        for a in adds[o]:
                            if oc < dist[a]:
                                dist[a] = oc
                                sup[a] = o
                                heappush(heap, (oc << shift) | a)
        if dist[fact_g] == INF:
            return INF
        # deps[q]: the facts whose support has precondition q
        deps = [[] for _ in empty_f]
        for a in range(n_all):
            o = sup[a]
            if o >= 0:
                for q in pre[o]:
                    deps[q].append(a)
        dist0 = dist[:]  # for tie-breaking: how far a value has dropped
        h = 0
        while dist[fact_g]:
            # 2. Goal zone (status 1): facts with a zero-cost
            # precondition-choice path to G.
            status = zeros[:]
            status[fact_g] = 1
            zone = [fact_g]
            for a in zone:  # grows while it is walked
                for o in add_of[a]:
                    if not cost[o]:
                        p = pcf[o]
                        if p >= 0 and not status[p]:
                            status[p] = 1
                            zone.append(p)
            # 3. The part R reachable from the state without entering the zone
            # (an operator applies once all its preconditions are in R), found
            # by delete-and-rederive against the full relaxed reachability:
            # facts whose support (``sup``) derivation uses a zone fact are
            # marked (status 2) along ``deps``, then those with another
            # derivation are re-derived.  An operator applies in R when
            # pcf[o] >= 0, it has no effect in the zone (``enters``) and no
            # precondition is in the zone or marked.
            enters = zero_ops[:]
            entering = []  # the operators with an effect in the zone, once each
            marked = []
            for z in zone:
                for o in add_of[z]:  # enters the zone: in R it adds nothing
                    if not enters[o]:
                        enters[o] = 1
                        entering.append(o)
                        for a in adds[o]:
                            if sup[a] == o and not status[a]:
                                status[a] = 2
                                marked.append(a)
            for b in chain(zone, marked):  # marked grows while it is walked
                for a in deps[b]:
                    if not status[a]:
                        status[a] = 2
                        marked.append(a)
            stack = []
            for b in marked:
                if status[b] == 2:
                    for o in add_of[b]:
                        if pcf[o] >= 0 and not enters[o]:
                            for q in pre[o]:
                                if status[q]:
                                    break
                            else:
                                status[b] = 0
                                stack.append(b)
                                break
            while stack:
                b = stack.pop()
                for o in pre_of[b]:
                    for a in adds[o]:
                        if status[a] == 2:
                            break
                    else:
                        continue  # nothing of o's to re-derive
                    if pcf[o] < 0 or enters[o]:
                        continue
                    for q in pre[o]:
                        if status[q]:
                            break
                    else:
                        for a in adds[o]:
                            if status[a] == 2:
                                status[a] = 0
                                stack.append(a)
            # The cut: operators applicable in R with an effect in the zone.
            # Zone facts have hmax >= hmax(G) > 0, so no state fact is in it.
            cut = []
            for o in entering:
                if pcf[o] >= 0:
                    for q in pre[o]:
                        if status[q]:
                            break
                    else:
                        cut.append(o)
            # 4. The cut's cost; the zero-cost goal operator never is in a cut
            # (its choice is in the zone), so m > 0 and every round makes at
            # least one more operator free: at most n_ops rounds.
            m = min([cost[o] for o in cut])
            h += m
            # Lower the cut's costs, then update hmax incrementally: values
            # only drop, starting at the cut's effects; an operator is
            # re-examined when its precondition choice drops.
            queue = []
            # The new values of the cut's operators are taken before any
            # fact drops: one cut operator's effect can be another's choice,
            # and the choice is the maximum only until the queue re-examines it.
            seeds = []
            for o in cut:
                cost[o] -= m
                seeds.append(dist[pcf[o]] + cost[o])
            for o, oc in zip(cut, seeds):
                for a in adds[o]:
                    if oc < dist[a]:
                        dist[a] = oc
                        queue.append((oc << shift) | a)
            queue.sort()  # a sorted list is a heap
            while queue:
                key = heappop(queue)
                f = key & fmask
                c = key >> shift
                if c > dist[f]:
                    continue
                for o, others in pre_rest[f]:
                    if pcf[o] != f:
                        continue  # its maximum is elsewhere: unchanged
                    best, choice = c, f
                    for q in others:  # f itself would change nothing
                        dq = dist[q]
                        if dq > best or (dq == best and dist0[q] < dist0[choice]):
                            best, choice = dq, q
                    pcf[o] = choice
                    oc = best + cost[o]
                    for a in adds[o]:
                        if oc < dist[a]:
                            dist[a] = oc
                            heappush(queue, (oc << shift) | a)
            if check_round is not None:
                check_round(pre, adds, cost, facts, status, cut, dist, pcf)
        return h

    return lmcut
