"""LM-cut (Helmert and Domshlak 2009): an admissible sum of disjoint
action landmarks found as cuts in hmax justification graphs.

Negative preconditions and goals are ignored (the relaxation only loses
conditions, so every cut is still a landmark of the real task).  Two extra
facts make the graph rooted: ``I`` is a precondition of every operator without
preconditions, and a zero-cost goal operator turns the goals into one fact
``G``.  Each round: hmax with the current costs, recording every operator's
precondition choice (the precondition reached last, i.e. one with maximal
hmax); the goal zone (facts that reach G through zero-cost edges); the cut
(operators leading from the part reachable from the state, without entering
the goal zone, into the goal zone); add its minimum cost to h and subtract it
from the cut's costs.  Stop when hmax(G) = 0.

hmax is computed in full once per state (a bucket queue for small costs);
after each cut it is updated incrementally from the cut's effects, as in
Fast Downward: values only drop, and an operator is re-examined only when its
precondition choice drops.
"""
from __future__ import annotations

from heapq import heappop, heappush

from ocplan.search.heuristics.base import INF, Heuristic, make_decoder
from ocplan.task.strips import GroundTask


class LMCutHeuristic(Heuristic):
    name = "lmcut"
    admissible = True
    consistent = False

    def __init__(self, task: GroundTask) -> None:
        super().__init__(task)
        n = task.n_facts
        fact_i, fact_g = n, n + 1
        n_all = n + 2
        pre = [tuple(sorted(set(op.pre))) or (fact_i,) for op in task.operators]
        adds = [tuple(sorted(set(op.add))) for op in task.operators]
        costs = list(task.cost)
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
        use_buckets = n_buckets <= 1 << 16
        buckets: list[list[int]] = [[] for _ in range(n_buckets if use_buckets else 0)]

        def lmcut(state, decode=decode, fact_i=fact_i, fact_g=fact_g,
                  inf_dist=[INF] * n_all, minus=[-1] * n_ops,
                  false_facts=[False] * n_all, pre_count=[len(p) for p in pre],
                  pre_of=[tuple(x) for x in pre_of], add_of=[tuple(x) for x in add_of],
                  adds=adds, base_costs=costs, shift=shift, fmask=(1 << shift) - 1,
                  heappush=heappush, heappop=heappop, bk=buckets, use_buckets=use_buckets,
                  pre=tuple(pre), empty=range(n_all)):
            facts = decode(state)
            facts.append(fact_i)  # the largest id: the list stays sorted
            cost = base_costs[:]
            h = 0
            # hmax under the original costs.  An operator is triggered when
            # its last precondition is reached; that one has the largest
            # hmax (Dijkstra order), so it is the precondition choice.
            dist = inf_dist[:]
            left = pre_count[:]
            pcf = minus[:]
            by_pcf = [[] for _ in empty]  # the justification graph: ops by choice
            for f in facts:
                dist[f] = 0
            if use_buckets:
                bk[0] += facts
                c = top = 0
                while c <= top:
                    for f in bk[c]:
                        if dist[f] < c:
                            continue
                        for o in pre_of[f]:
                            k = left[o] - 1
                            left[o] = k
                            if not k:
                                pcf[o] = f
                                by_pcf[f].append(o)
                                oc = c + cost[o]
                                for a in adds[o]:
                                    if oc < dist[a]:
                                        dist[a] = oc
                                        bk[oc].append(a)
                                        if oc > top:
                                            top = oc
                    bk[c].clear()
                    c += 1
            else:
                heap = facts[:]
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
                            by_pcf[f].append(o)
                            oc = c + cost[o]
                            for a in adds[o]:
                                if oc < dist[a]:
                                    dist[a] = oc
                                    heappush(heap, (oc << shift) | a)
            if dist[fact_g] == INF:
                return INF
            while True:
                if dist[fact_g] == 0:
                    return h
                # Goal zone: facts with a zero-cost justification path to G.
                zone = false_facts[:]
                zone[fact_g] = True
                stack = [fact_g]
                while stack:
                    a = stack.pop()
                    for o in add_of[a]:
                        p = pcf[o]
                        if p >= 0 and not cost[o] and not zone[p]:
                            zone[p] = True
                            stack.append(p)
                # Reach from the state along justification edges (an operator
                # leaves its precondition choice) without entering the goal
                # zone; the operators that would enter it form the cut.
                reached = false_facts[:]
                for f in facts:
                    reached[f] = True
                stack = facts[:]
                cut = []
                while stack:
                    f = stack.pop()
                    for o in by_pcf[f]:
                        entered = False
                        for a in adds[o]:
                            if zone[a]:
                                entered = True
                            elif not reached[a]:
                                reached[a] = True
                                stack.append(a)
                        if entered:
                            cut.append(o)
                m = min([cost[o] for o in cut])
                h += m
                # Lower the cut's costs, then update hmax incrementally: values
                # only drop, starting at the cut's effects; an operator is
                # re-examined when its precondition choice drops.
                queue = []
                for o in cut:  # each operator at most once: facts are visited once
                    cost[o] -= m
                    oc = dist[pcf[o]] + cost[o]
                    for a in adds[o]:
                        if oc < dist[a]:
                            dist[a] = oc
                            heappush(queue, (oc << shift) | a)
                while queue:
                    key = heappop(queue)
                    f = key & fmask
                    c = key >> shift
                    if c > dist[f]:
                        continue
                    for o in pre_of[f]:
                        if pcf[o] != f:
                            continue  # its maximum is elsewhere: unchanged
                        best, choice = c, f
                        for q in pre[o]:
                            if dist[q] > best:
                                best, choice = dist[q], q
                        if choice != f:
                            pcf[o] = choice
                            by_pcf[f].remove(o)
                            by_pcf[choice].append(o)
                        oc = best + cost[o]
                        for a in adds[o]:
                            if oc < dist[a]:
                                dist[a] = oc
                                heappush(queue, (oc << shift) | a)

        self.function = lmcut
