"""The parameterised heap Dijkstra of the delete relaxation, for the tests.

One loop for sums (hadd) and maxima (hmax), best supporters recorded or not,
with the operators' two counters packed in one int (costs above
``count_bits``, unreached preconditions below).  The heuristics run
specialised loops (ocplan/search/heuristics/dijkstra.py); the tests check
that those give this reference's values and relaxed plans.
"""
from heapq import heappop, heappush

from ocplan.search.heuristics.base import INF

from ocplan.search.heuristics.dijkstra import _constant
from ocplan.search.heuristics.relaxed_task import RelaxedTask


def heap_exploration(rt: RelaxedTask, finish, combine: str = "sum", supporters: bool = True):
    """``state -> finish(...)`` by Dijkstra on a heap; ``combine``: "sum" (hadd)
    or "max" (hmax); ``supporters``: record each fact's best supporter in
    ``sup`` (for relaxed plans; otherwise ``sup`` is left alone)."""
    goals, n_goals = rt.goals, len(rt.goals)
    if not n_goals:
        return _constant(finish.empty)

    def explore(state, decode=rt.decode, inf_dist=[INF] * rt.n_facts,
                packed0=list(rt.pre_count), summing=combine == "sum", record=supporters,
                pre=rt.pre, adds=rt.adds, costs=rt.costs, no_pre=rt.no_pre, goals=goals,
                n_goals=n_goals, sup=[-1] * rt.n_facts, shift=rt.shift, rt=rt,
                heap_phase=heap_phase, heappush=heappush, finish=finish,
                unreachable=finish.unreachable):
        facts = decode(state)
        dist = inf_dist[:]
        packed = packed0[:]
        for f in facts:
            dist[f] = 0
        if record:
            for f in facts:
                sup[f] = -1
        heap = facts  # ascending fact ids with cost 0: already a heap
        for o in no_pre:
            c = costs[o]
            for a in adds[o]:
                if c < dist[a]:
                    dist[a] = c
                    if record:
                        sup[a] = o
                    heappush(heap, (c << shift) | a)
        if heap_phase(rt, heap, n_goals, dist, packed, sup, summing, record):
            return unreachable
        return finish(goals, sup, pre, costs, dist)

    return explore


def heap_phase(rt: RelaxedTask, heap: list[int], todo: int, dist: list, packed: list[int],
               sup: list[int], summing: bool, record: bool, heappop=heappop,
               heappush=heappush) -> int:
    """Dijkstra on ``heap`` (``cost << shift | fact`` keys) until it is empty
    or ``todo`` more goals are reached: updates ``dist``, ``packed`` and (when
    ``record``) ``sup``; returns the number of goals left unreached."""
    pre_of, adds, costs, is_goal = rt.pre_of, rt.adds, rt.costs, rt.is_goal
    cbits = rt.count_bits
    cmask, shift, fmask = (1 << cbits) - 1, rt.shift, rt.fact_mask
    while heap:
        key = heappop(heap)
        f = key & fmask
        c = key >> shift
        if c > dist[f]:
            continue  # stale entry
        if is_goal[f]:
            todo -= 1
            if not todo:
                break
        if summing:  # add c to the costs part, count one precondition
            inc, base = (c << cbits) - 1, 0
        else:  # count only; c is the largest precondition cost so far
            inc, base = -1, c
        for o in pre_of[f]:
            v = packed[o] + inc
            packed[o] = v
            if not v & cmask:
                oc = (v >> cbits) + base + costs[o]
                for a in adds[o]:
                    if oc < dist[a]:
                        dist[a] = oc
                        if record:
                            sup[a] = o
                        heappush(heap, (oc << shift) | a)
    return todo
