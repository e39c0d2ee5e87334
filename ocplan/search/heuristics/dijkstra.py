"""The Dijkstra-style exploration of the delete relaxation (generalised
Dijkstra): the cost of every fact until the goals are reached, an operator's
cost being the sum (hadd) or the maximum (hmax) of its preconditions' costs
plus its own.

Per call: one copy of the distance list and of the operators' counters,
then facts leave the queue in cost order; the exploration stops as soon as
every goal is reached.  Two queues:

- a heap of ``cost << shift | fact`` ints, any non-negative integer costs:
  ``heap_sum_exploration`` (hadd, best supporters recorded or not) and
  ``heap_max_exploration`` (hmax), each on its own loop; the tests check both
  against one parameterised reference (tests/search/search_dijkstra_reference.py);
- ``bucket_exploration``: sums of small integer costs (``small_costs``), one
  list per cost (appends instead of heap operations); facts of equal cost
  leave in the order they were reached (FIFO), as in pyperplan and Fast
  Downward, so its best supporters are theirs.

In the bucket queue one int per operator packs two counters: the sum of its
reached preconditions' costs above ``count_bits``, the number of
preconditions still unreached below; one list update per (fact, operator)
instead of two.  ``heap_sum_exploration`` keeps the two in separate lists
(large costs would make the packed ints multi-digit).  hmax needs only the
count: facts leave in cost order, so the precondition reached last has the
largest cost.

A ``finish(goals, sup, pre, costs, dist)`` function makes the result once the
goals are reached (``hadd_value``, ``hmax_value``, ``relaxed_plan``,
``hadd_and_plan``); its ``empty`` and ``unreachable`` attributes are the
results without goals and with an unreachable goal.

The tables are default arguments of the returned functions: inside the call
they are local variables (LOAD_FAST), the cheapest lookup CPython has.
"""
from __future__ import annotations

from heapq import heappop, heappush

from ocplan.search.heuristics.base import INF, DeadEndMemory
from ocplan.search.heuristics.relaxed_task import RelaxedTask, extract_plan

# The bucket queue is used when operator costs are at most BUCKET_MAX_COST
# (larger ones leave most buckets empty); buckets cover costs below
# BUCKET_LIMIT, a heap the rest (hadd can grow exponentially).
BUCKET_MAX_COST = 100
BUCKET_LIMIT = 1024  # > BUCKET_MAX_COST


def _answers(empty, unreachable):
    def mark(finish):
        finish.empty, finish.unreachable = empty, unreachable
        return finish
    return mark


@_answers(empty=0, unreachable=INF)
def hadd_value(goals, sup, pre, costs, dist):
    """hadd: the sum of the goals' costs."""
    return sum([dist[g] for g in goals])


@_answers(empty=0, unreachable=INF)
def hmax_value(goals, sup, pre, costs, dist):
    """hmax: the largest of the goals' costs."""
    return max([dist[g] for g in goals])


@_answers(empty=(0, ()), unreachable=(INF, ()))
def relaxed_plan(goals, sup, pre, costs, dist):
    """hFF: (the cost of the best supporters' relaxed plan, its operators)."""
    return extract_plan(goals, sup, pre, costs)


@_answers(empty=(0, ()), unreachable=(INF, ()))
def hadd_and_plan(goals, sup, pre, costs, dist):
    """(hadd, the best supporters' relaxed plan): hadd's preferred operators
    come from the plan."""
    return sum([dist[g] for g in goals]), extract_plan(goals, sup, pre, costs)[1]


def _constant(value):
    """The exploration of a task without goals."""
    return lambda state: value


def small_costs(rt: RelaxedTask) -> bool:
    """Whether the bucket queue handles the task's costs."""
    return (max(rt.costs, default=0) <= BUCKET_MAX_COST
            and all(isinstance(c, int) for c in rt.costs))


def sum_exploration(rt: RelaxedTask, finish, supporters: bool = True, lifo: bool = False):
    """The exploration for sums (hadd, hFF's best supporters): the bucket queue
    where ``small_costs``, else the heap (``heap_sum_exploration``).
    ``lifo``: facts of equal cost leave the bucket queue last in, first out.
    Behind a ``DeadEndMemory``: an exploration that misses a goal has reached
    the relaxed fixpoint, remembered; states within it are answered at once."""
    memory = DeadEndMemory()
    unreachable = finish.unreachable

    def dead(dist):
        if memory.size:
            reached = 0
            for f, d in enumerate(dist):
                if d != INF:
                    reached |= 1 << f
            memory.remember(reached)
        return unreachable

    if small_costs(rt):
        explore = bucket_exploration(rt, finish, lifo, dead)
    else:
        explore = heap_sum_exploration(rt, finish, supporters, dead)
    if not rt.goals or not memory.size:
        return explore

    def remembering(state, explore=explore, knows=memory.knows, unreachable=unreachable):
        if knows(state):
            return unreachable
        return explore(state)

    return remembering


def heap_sum_exploration(rt: RelaxedTask, finish, supporters: bool, dead):
    """``state -> finish(...)`` by Dijkstra for sums on a heap; ``supporters``:
    record each fact's best supporter in ``sup`` (for relaxed plans);
    ``dead(dist)``: the answer when a goal is unreachable (``sum_exploration``)."""
    # Own loop, measured to pay: with large costs packed counters become
    # multi-digit ints; separate sum and count lists keep every int small.
    goals, n_goals = rt.goals, len(rt.goals)
    if not n_goals:
        return _constant(finish.empty)

    def explore(state, decode=rt.decode, inf_dist=[INF] * rt.n_facts,
                zero_ops=[0] * len(rt.costs), pre_count=rt.pre_count,
                pre_of=rt.pre_of, pre=rt.pre, adds=rt.adds, costs=rt.costs,
                no_pre=rt.no_pre, is_goal=rt.is_goal, goals=goals, n_goals=n_goals,
                sup=[-1] * rt.n_facts, record=supporters, shift=rt.shift,
                fmask=rt.fact_mask, heappush=heappush, heappop=heappop,
                finish=finish, dead=dead):
        facts = decode(state)
        dist = inf_dist[:]
        left = pre_count[:]
        acc = zero_ops[:]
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
        todo = n_goals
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
            for o in pre_of[f]:
                acc[o] += c
                n = left[o] - 1
                left[o] = n
                if not n:
                    oc = acc[o] + costs[o]
                    for a in adds[o]:
                        if oc < dist[a]:
                            dist[a] = oc
                            if record:
                                sup[a] = o
                            heappush(heap, (oc << shift) | a)
        if todo:
            return dead(dist)
        return finish(goals, sup, pre, costs, dist)

    return explore


def heap_max_exploration(rt: RelaxedTask, finish):
    """``state -> finish(...)`` by Dijkstra for maxima on a heap."""
    # Own loop, measured to pay: a plain count per operator (the precondition
    # popped last has the largest cost) needs no packed counters nor branches.
    goals, n_goals = rt.goals, len(rt.goals)
    if not n_goals:
        return _constant(finish.empty)

    def explore(state, decode=rt.decode, inf_dist=[INF] * rt.n_facts,
                pre_count=rt.pre_count, pre_of=rt.pre_of, pre=rt.pre, adds=rt.adds,
                costs=rt.costs, no_pre=rt.no_pre, is_goal=rt.is_goal, goals=goals,
                n_goals=n_goals, sup=[-1] * rt.n_facts, shift=rt.shift,
                fmask=rt.fact_mask, heappush=heappush, heappop=heappop,
                finish=finish, unreachable=finish.unreachable):
        facts = decode(state)
        dist = inf_dist[:]
        left = pre_count[:]
        for f in facts:
            dist[f] = 0
        heap = facts  # ascending fact ids with cost 0: already a heap
        for o in no_pre:
            c = costs[o]
            for a in adds[o]:
                if c < dist[a]:
                    dist[a] = c
                    heappush(heap, (c << shift) | a)
        todo = n_goals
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
            for o in pre_of[f]:
                n = left[o] - 1
                left[o] = n
                if not n:
                    oc = c + costs[o]
                    for a in adds[o]:
                        if oc < dist[a]:
                            dist[a] = oc
                            heappush(heap, (oc << shift) | a)
        if todo:
            return unreachable
        return finish(goals, sup, pre, costs, dist)

    return explore


def overflow_phase(rt: RelaxedTask, heap: list[int], todo: int, dist: list,
                   packed: list[int], sup: list[int], heappop=heappop,
                   heappush=heappush) -> int:
    """The bucket queue's costs from ``BUCKET_LIMIT`` on: Dijkstra for sums on
    ``heap`` (``cost << shift | fact`` keys, the packed counters of
    ``bucket_exploration``) until it is empty or ``todo`` more goals are
    reached, best supporters recorded; returns the goals left unreached."""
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
        inc = (c << cbits) - 1  # add c to the costs part, count one precondition
        for o in pre_of[f]:
            v = packed[o] + inc
            packed[o] = v
            if not v & cmask:
                oc = (v >> cbits) + costs[o]
                for a in adds[o]:
                    if oc < dist[a]:
                        dist[a] = oc
                        sup[a] = o
                        heappush(heap, (oc << shift) | a)
    return todo


def bucket_exploration(rt: RelaxedTask, finish, lifo: bool, dead):
    """``state -> finish(...)`` by Dijkstra for sums on a bucket queue (one
    list per integer cost below ``BUCKET_LIMIT``, kept between calls), best
    supporters recorded.  Costs from ``BUCKET_LIMIT`` on go to a heap of
    ``cost << shift | fact`` ints, processed after the buckets.

    Facts of equal cost leave first in, first out, or with ``lifo`` last in,
    first out (as Fast Downward's bucket queue): the hadd values are the same,
    the best supporters among those of equal cost differ, and so do the
    relaxed plans; the lama search's hFF uses ``lifo``
    (``ocplan.search.registry``).  ``dead`` as ``heap_sum_exploration``'s."""
    goals, n_goals = rt.goals, len(rt.goals)
    if not n_goals:
        return _constant(finish.empty)
    if lifo:
        return _lifo_bucket_exploration(rt, finish, dead)
    cbits = rt.count_bits

    def explore(state, decode=rt.decode, inf_dist=[INF] * rt.n_facts,
                packed0=list(rt.pre_count), cbits=cbits, cmask=(1 << cbits) - 1,
                pre_of=rt.pre_of, pre=rt.pre, adds=rt.adds, costs=rt.costs,
                no_pre=rt.no_pre, is_goal=rt.is_goal, goals=goals,
                n_goals=n_goals, sup=[-1] * rt.n_facts,
                bk=[[] for _ in range(BUCKET_LIMIT)], limit=BUCKET_LIMIT,
                shift=rt.shift, rt=rt, overflow_phase=overflow_phase, heappush=heappush,
                finish=finish, dead=dead):
        facts = decode(state)
        dist = inf_dist[:]
        packed = packed0[:]
        for f in facts:
            dist[f] = 0
            sup[f] = -1
        bk[0] += facts
        top = 0
        overflow: list[int] = []
        for o in no_pre:
            c = costs[o]  # at most BUCKET_MAX_COST, below limit: to a bucket
            for a in adds[o]:
                if c < dist[a]:
                    dist[a] = c
                    sup[a] = o
                    bk[c].append(a)
            if c > top:
                top = c
        todo = n_goals
        c = 0
        while c <= top and todo:
            for f in bk[c]:  # also visits facts appended meanwhile (zero costs)
                if dist[f] < c:
                    continue  # reached more cheaply since it was queued here
                if is_goal[f]:
                    todo -= 1
                    if not todo:
                        break
                inc = (c << cbits) - 1
                for o in pre_of[f]:
                    v = packed[o] + inc
                    packed[o] = v
                    if not v & cmask:
                        oc = (v >> cbits) + costs[o]
                        for a in adds[o]:
                            if oc < dist[a]:
                                dist[a] = oc
                                sup[a] = o
                                if oc < limit:
                                    bk[oc].append(a)
                                    if oc > top:
                                        top = oc
                                else:
                                    heappush(overflow, (oc << shift) | a)
            bk[c].clear()
            c += 1
        for k in range(c, top + 1):
            bk[k].clear()
        if overflow and todo:  # costs >= limit: on a heap
            todo = overflow_phase(rt, overflow, todo, dist, packed, sup)
        if todo:
            return dead(dist)
        return finish(goals, sup, pre, costs, dist)

    return explore


def _lifo_bucket_exploration(rt: RelaxedTask, finish, dead):
    """``bucket_exploration`` with last in, first out buckets."""
    # Own loop: the other one iterates over a bucket, this one pops from it;
    # one shared loop would test the order per fact.
    goals, n_goals = rt.goals, len(rt.goals)
    cbits = rt.count_bits

    def explore(state, decode=rt.decode, inf_dist=[INF] * rt.n_facts,
                packed0=list(rt.pre_count), cbits=cbits, cmask=(1 << cbits) - 1,
                pre_of=rt.pre_of, pre=rt.pre, adds=rt.adds, costs=rt.costs,
                no_pre=rt.no_pre, is_goal=rt.is_goal, goals=goals,
                n_goals=n_goals, sup=[-1] * rt.n_facts,
                bk=[[] for _ in range(BUCKET_LIMIT)], limit=BUCKET_LIMIT,
                shift=rt.shift, rt=rt, overflow_phase=overflow_phase, heappush=heappush,
                finish=finish, dead=dead):
        facts = decode(state)
        dist = inf_dist[:]
        packed = packed0[:]
        for f in facts:
            dist[f] = 0
            sup[f] = -1
        bk[0] += facts
        top = 0
        overflow: list[int] = []
        for o in no_pre:
            c = costs[o]  # at most BUCKET_MAX_COST, below limit: to a bucket
            for a in adds[o]:
                if c < dist[a]:
                    dist[a] = c
                    sup[a] = o
                    bk[c].append(a)
            if c > top:
                top = c
        todo = n_goals
        c = 0
        while c <= top and todo:
            bucket = bk[c]
            pop = bucket.pop
            while bucket:  # last in, first out; also facts appended meanwhile
                f = pop()
                if dist[f] < c:
                    continue  # reached more cheaply since it was queued here
                if is_goal[f]:
                    todo -= 1
                    if not todo:
                        break
                inc = (c << cbits) - 1
                for o in pre_of[f]:
                    v = packed[o] + inc
                    packed[o] = v
                    if not v & cmask:
                        oc = (v >> cbits) + costs[o]
                        for a in adds[o]:
                            if oc < dist[a]:
                                dist[a] = oc
                                sup[a] = o
                                if oc < limit:
                                    bk[oc].append(a)
                                    if oc > top:
                                        top = oc
                                else:
                                    heappush(overflow, (oc << shift) | a)
            bucket.clear()
            c += 1
        for k in range(c, top + 1):
            bk[k].clear()
        if overflow and todo:  # costs >= limit: on a heap
            todo = overflow_phase(rt, overflow, todo, dist, packed, sup)
        if todo:
            return dead(dist)
        return finish(goals, sup, pre, costs, dist)

    return explore
