"""Delete-relaxation heuristics hmax, hadd and hFF on flat int arrays.

The relaxation ignores delete effects and negative conditions (negative
preconditions and negative goals).  Dropping conditions only makes the relaxed
task easier, so hmax stays admissible, and a goal that is unreachable even so
is unreachable in the real task: h = inf marks a true dead end.

Per task we build, once: ``pre_of[f]`` (operators with f as a precondition),
``pre_count[o]``, ``adds[o]``, ``costs[o]`` and the operators without
preconditions.  Per call: one copy of the counter list and of the distance
list, then a generalised Dijkstra (a heap of ``cost << shift | fact`` ints, so
the heap compares plain ints, not tuples), stopped as soon as every goal is
reached.  Unit-cost tasks get layered variants of hmax and hFF that need no
heap: relaxed planning graph layers as bitmasks, one call of a compiled
decision tree (``relaxed_step_function``) per layer.

The functions below take their tables as default arguments: inside the call
they are local variables (LOAD_FAST), which is the cheapest lookup CPython has.
"""
from __future__ import annotations

from heapq import heappop, heappush

from ocplan.search.heuristics.base import (INF, Heuristic, make_decoder, preferred_in_task,
                                           relaxed_view)
from ocplan.task.strips import GroundTask


# hadd-style Dijkstra runs on a bucket queue when operator costs are at most
# BUCKET_MAX_COST; buckets cover costs below BUCKET_LIMIT, a heap the rest.
BUCKET_MAX_COST = 100
BUCKET_LIMIT = 1024
COUNT_BITS = 8  # preconditions per operator < 256 in the packed counters
# The compiled tree costs 2-8 us per precondition literal to build (oc
# paper-16, 102k literals: 0.4-0.8 s; grid p02, 12k: 0.08 s; satellite p06,
# 2.6k: 0.008 s; miconic p04, 0.8k: 0.002 s); per operator it varies more.
TREE_SECONDS_PER_LITERAL = 4e-6
# The pending lists run until they have cost this many times the tree's
# estimated compilation: the tree saves only part of their time per state, so
# it pays off only if enough states follow.
TREE_RENT_FACTOR = 2.0
CALIBRATION_STATES = 16  # states layered both ways before the tree is kept or dropped


class RelaxedTask:
    """The delete relaxation of a task as flat lists (positive conditions only)."""

    def __init__(self, task: GroundTask) -> None:
        n = task.n_facts
        ops = task.operators
        self.n_facts = n
        self.pre = [tuple(sorted(set(op.pre))) for op in ops]
        self.adds = [tuple(sorted(set(op.add))) for op in ops]
        self.costs = list(task.cost)
        self.pre_count = [len(p) for p in self.pre]
        pre_of: list[list[int]] = [[] for _ in range(n)]
        for o, pre in enumerate(self.pre):
            for f in pre:
                pre_of[f].append(o)
        self.pre_of = [tuple(x) for x in pre_of]
        self.no_pre = tuple(o for o, c in enumerate(self.pre_count) if c == 0)
        self.goals = tuple(sorted(set(task.goal)))
        is_goal = [0] * n
        for f in self.goals:
            is_goal[f] = 1
        self.is_goal = is_goal
        self.shift = max(1, n.bit_length())
        self.fact_mask = (1 << self.shift) - 1
        self.decode = make_decoder(n)
        self.pre_mask = list(task.pre_mask)
        self.unit_cost = all(c == 1 for c in self.costs)


def _hadd_function(rt: RelaxedTask):
    """hadd for any non-negative integer costs."""
    goals, n_goals = rt.goals, len(rt.goals)

    def hadd(state, decode=rt.decode, inf_dist=[INF] * rt.n_facts,
                zero_ops=[0] * len(rt.costs), pre_count=rt.pre_count,
                pre_of=rt.pre_of, adds=rt.adds, costs=rt.costs, no_pre=rt.no_pre,
                is_goal=rt.is_goal, goals=goals, n_goals=n_goals, shift=rt.shift,
                fmask=rt.fact_mask, heappush=heappush, heappop=heappop):
        if not n_goals:
            return 0
        facts = decode(state)
        dist = inf_dist[:]
        left = pre_count[:]
        acc = zero_ops[:]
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
                acc[o] += c
                n = left[o] - 1
                left[o] = n
                if not n:
                    oc = acc[o] + costs[o]
                    for a in adds[o]:
                        if oc < dist[a]:
                            dist[a] = oc
                            heappush(heap, (oc << shift) | a)
        if todo:
            return INF
        return sum([dist[g] for g in goals])

    return hadd


def _hmax_function(rt: RelaxedTask):
    """hmax for any non-negative integer costs."""
    goals, n_goals = rt.goals, len(rt.goals)

    def hmax(state, decode=rt.decode, inf_dist=[INF] * rt.n_facts,
                zero_ops=[0] * len(rt.costs), pre_count=rt.pre_count,
                pre_of=rt.pre_of, adds=rt.adds, costs=rt.costs, no_pre=rt.no_pre,
                is_goal=rt.is_goal, goals=goals, n_goals=n_goals, shift=rt.shift,
                fmask=rt.fact_mask, heappush=heappush, heappop=heappop):
        if not n_goals:
            return 0
        facts = decode(state)
        dist = inf_dist[:]
        left = pre_count[:]
        acc = zero_ops[:]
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
                if c > acc[o]:
                    acc[o] = c
                n = left[o] - 1
                left[o] = n
                if not n:
                    oc = acc[o] + costs[o]
                    for a in adds[o]:
                        if oc < dist[a]:
                            dist[a] = oc
                            heappush(heap, (oc << shift) | a)
        if todo:
            return INF
        return max([dist[g] for g in goals])

    return hmax


class HMaxHeuristic(Heuristic):
    name = "hmax"
    admissible = True
    consistent = True

    def __init__(self, task: GroundTask) -> None:
        super().__init__(task)
        task, _ = relaxed_view(task)
        rt = RelaxedTask(task)
        self.function = _hmax_mask_function(task, rt) if rt.unit_cost else _hmax_function(rt)


def _bucket_ok(rt: RelaxedTask) -> bool:
    """The bucket Dijkstra handles small integer costs and < 256 preconditions."""
    return (max(rt.costs, default=0) <= BUCKET_MAX_COST
            and all(isinstance(c, int) for c in rt.costs)
            and max(rt.pre_count, default=0) < 1 << COUNT_BITS)


class HAddHeuristic(Heuristic):
    """hadd; its preferred operators (as Fast Downward's add()) are those of the
    relaxed plan of hadd best supporters whose positive preconditions hold.
    Small integer costs use the bucket-queue Dijkstra (same values as the heap
    one, ``_hadd_function``, 1.1-1.3x faster per call on 18k-operator tasks)."""

    name = "hadd"
    preferred_operators = True

    def __init__(self, task: GroundTask) -> None:
        super().__init__(task)
        task, owner = relaxed_view(task)
        rt = RelaxedTask(task)
        if _bucket_ok(rt):
            self.function = _hff_bucket_functions(rt, _hadd_value)
            both = _hff_bucket_functions(rt, _hadd_and_preferred)
        else:
            self.function = _hadd_function(rt)
            plan_fn = _hff_functions(rt)
            hadd = self.function

            def both(state, plan_fn=plan_fn, hadd=hadd):  # two passes: rare (big costs)
                h = hadd(state)
                return h, (plan_fn(state)[1] if h != INF else ())

        def hadd_preferred(state, both=both, pre_mask=rt.pre_mask):
            h, plan = both(state)
            return h, [o for o in plan if (state & pre_mask[o]) == pre_mask[o]]

        self.preferred_function = preferred_in_task(hadd_preferred, owner)


def _hff_functions(rt: RelaxedTask):
    """hFF with hadd best supporters (as in Fast Downward): returns a function
    ``state -> (h, relaxed plan operator ids)``, any non-negative costs."""
    goals, n_goals = rt.goals, len(rt.goals)
    supporter = [-1] * rt.n_facts  # valid only for facts reached in this call

    def hff_plan(state, decode=rt.decode, inf_dist=[INF] * rt.n_facts,
                 zero_ops=[0] * len(rt.costs), pre_count=rt.pre_count,
                 pre_of=rt.pre_of, pre=rt.pre, adds=rt.adds, costs=rt.costs,
                 no_pre=rt.no_pre, is_goal=rt.is_goal, goals=goals, n_goals=n_goals,
                 shift=rt.shift, fmask=rt.fact_mask, sup=supporter,
                 heappush=heappush, heappop=heappop):
        if not n_goals:
            return 0, ()
        facts = decode(state)
        dist = inf_dist[:]
        left = pre_count[:]
        acc = zero_ops[:]
        for f in facts:
            dist[f] = 0
            sup[f] = -1
        heap = facts
        for o in no_pre:
            c = costs[o]
            for a in adds[o]:
                if c < dist[a]:
                    dist[a] = c
                    sup[a] = o
                    heappush(heap, (c << shift) | a)
        todo = n_goals
        while heap:
            key = heappop(heap)
            f = key & fmask
            c = key >> shift
            if c > dist[f]:
                continue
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
                            sup[a] = o
                            heappush(heap, (oc << shift) | a)
        if todo:
            return INF, ()
        return _extract(goals, sup, pre, costs)

    return hff_plan


def _hff_bucket_functions(rt: RelaxedTask, finish=None):
    """hFF with hadd best supporters, Dijkstra on a bucket queue (one list per
    integer cost below ``BUCKET_LIMIT``, kept between calls): appends instead of
    heap operations, and facts of equal cost leave in the order they were
    reached (FIFO), as in pyperplan and Fast Downward.  Costs from
    ``BUCKET_LIMIT`` on (hadd can grow exponentially) go to a heap of
    ``cost << shift | fact`` ints, processed after the buckets.

    ``finish(goals, sup, pre, costs, dist)`` makes the result once the goals are
    reached (default: the relaxed plan, ``_extract``; ``_hadd_value`` for hadd);
    an unreachable goal gives ``finish.unreachable``."""
    goals, n_goals = rt.goals, len(rt.goals)
    supporter = [-1] * rt.n_facts
    if finish is None:
        finish = _extract_with_dist
    unreachable = getattr(finish, "unreachable", (INF, ()))
    empty = getattr(finish, "empty", (0, ()))
    # One int per operator packs two counters: the precondition cost sum so far
    # above COUNT_BITS, and the preconditions still unreached below; one list
    # update per (fact, operator) instead of two.
    count_mask = (1 << COUNT_BITS) - 1  # the caller checks pre_count <= count_mask
    buckets: list[list[int]] = [[] for _ in range(BUCKET_LIMIT)]

    def hff_bucket_plan(state, decode=rt.decode, inf_dist=[INF] * rt.n_facts,
                        packed0=list(rt.pre_count), cbits=COUNT_BITS, cmask=count_mask,
                        pre_of=rt.pre_of, pre=rt.pre, adds=rt.adds, costs=rt.costs,
                        no_pre=rt.no_pre, is_goal=rt.is_goal, goals=goals,
                        n_goals=n_goals, sup=supporter, bk=buckets, limit=BUCKET_LIMIT,
                        shift=rt.shift, fmask=rt.fact_mask, heappush=heappush,
                        heappop=heappop, finish=finish, unreachable=unreachable,
                        empty=empty):
        if not n_goals:
            return empty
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
            c = costs[o]
            for a in adds[o]:
                if c < dist[a]:
                    dist[a] = c
                    sup[a] = o
                    if c < limit:
                        bk[c].append(a)
                        if c > top:
                            top = c
                    else:
                        heappush(overflow, (c << shift) | a)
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
        while overflow and todo:  # costs >= limit: plain Dijkstra on a heap
            key = heappop(overflow)
            f = key & fmask
            c = key >> shift
            if c > dist[f]:
                continue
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
                            heappush(overflow, (oc << shift) | a)
        if todo:
            return unreachable
        return finish(goals, sup, pre, costs, dist)

    return hff_bucket_plan


def _extract_with_dist(goals, sup, pre, costs, dist):
    return _extract(goals, sup, pre, costs)


def _hadd_value(goals, sup, pre, costs, dist):
    """hadd from the bucket Dijkstra: the sum of the goals' costs."""
    return sum([dist[g] for g in goals])


_hadd_value.unreachable = INF  # type: ignore[attr-defined]
_hadd_value.empty = 0  # type: ignore[attr-defined]


def _hadd_and_preferred(goals, sup, pre, costs, dist):
    """(hadd, the hadd-supporter relaxed plan): preferred operators come from the plan."""
    return sum([dist[g] for g in goals]), _extract(goals, sup, pre, costs)[1]


def _hff_unit_functions(rt: RelaxedTask):
    """hFF for unit costs with hmax (layered) best supporters, as in FF."""
    goals, n_goals = rt.goals, len(rt.goals)
    supporter = [-1] * rt.n_facts

    def hff_unit_plan(state, decode=rt.decode, reached0=[False] * rt.n_facts,
                      pre_count=rt.pre_count, pre_of=rt.pre_of, pre=rt.pre,
                      adds=rt.adds, costs=rt.costs, no_pre=rt.no_pre,
                      is_goal=rt.is_goal, goals=goals, n_goals=n_goals, sup=supporter):
        layer = decode(state)
        reached = reached0[:]
        todo = n_goals
        for f in layer:
            reached[f] = True
            sup[f] = -1
            todo -= is_goal[f]
        if todo <= 0:
            return 0, ()
        left = pre_count[:]
        ready = list(no_pre)
        while True:
            for f in layer:
                for o in pre_of[f]:
                    n = left[o] - 1
                    left[o] = n
                    if not n:
                        ready.append(o)
            if not ready:
                return INF, ()
            layer = []
            for o in ready:
                for a in adds[o]:
                    if not reached[a]:
                        reached[a] = True
                        sup[a] = o
                        layer.append(a)
                        todo -= is_goal[a]
            if todo <= 0:
                break
            ready = []
        return _extract(goals, sup, pre, costs)

    return hff_unit_plan


def _extract(goals, sup, pre, costs):
    """Relaxed plan from best supporters: (its cost, its operator ids)."""
    plan = set()
    seen = set(goals)
    stack = list(goals)
    pop, push, add_seen, add_plan = stack.pop, stack.append, seen.add, plan.add
    while stack:
        o = sup[pop()]
        if o < 0 or o in plan:
            continue
        add_plan(o)
        for p in pre[o]:
            if p not in seen:
                add_seen(p)
                push(p)
    h = 0
    for o in plan:
        h += costs[o]
    return h, plan


def relaxed_step_function(task: GroundTask, rt: RelaxedTask, compile_after: int | None = None):
    """``step(R)``: the union of the add effects of all operators whose positive
    preconditions hold in the fact set ``R`` (a bitmask), as one compiled
    decision tree whose leaves OR precomputed constants.

    As the successor generator: an operator index (each operator filed under
    its key precondition) answers until it has cost the tree's estimated
    compilation (``ocplan.search.rent``); ``compile_after=N``: compile after
    the N-th call instead (0: at once)."""
    from ocplan.search.rent import rent_or_buy
    from ocplan.search.successors import compile_tree

    add_mask = task.add_mask
    pre_mask = rt.pre_mask
    lits = [[2 * f for f in pre] for pre in rt.pre]

    def leaf(ops: list[int]) -> list[str]:
        union = 0
        for o in ops:
            union |= add_mask[o]
        return [f"a |= {union}"] if union else []

    def deep(o: int) -> list[str]:
        return [f"if (state & {pre_mask[o]}) == {pre_mask[o]}:", f"    a |= {add_mask[o]}"]

    def compiled():
        return compile_tree("relaxed_adds", lits, task.n_facts, ["a = 0"], leaf, deep, "a")[1]

    def index():
        filed: list[list[tuple[int, int]]] = [[] for _ in range(task.n_facts)]
        free = 0
        for o, key in enumerate(task.key_preconditions()):
            if not add_mask[o]:
                continue
            if key >= 0:
                filed[key].append((pre_mask[o], add_mask[o]))
            else:
                free |= add_mask[o]

        def indexed(state, filed=filed, free=free, decode=rt.decode):
            a = free
            for f in decode(state):
                for pm, am in filed[f]:
                    if (state & pm) == pm:
                        a |= am
            return a

        return indexed

    return rent_or_buy(index, compiled, sum(rt.pre_count) * TREE_SECONDS_PER_LITERAL,
                       after_calls=compile_after)


def relaxed_layers_function(task: GroundTask, rt: RelaxedTask):
    """``layers(state)``: the relaxed layers R0 = state, R1, ... up to the
    first one holding the goal mask, or None when the goals are unreachable.

    Without a tree: each operator is filed under its precondition needed by
    the fewest operators; an operator joins a pending list when its filed
    fact is reached and leaves it once it fires, so each layer checks only
    operators not fired yet (oc paper-16: ~2x faster per layer than the
    compiled relaxed step, which also costs 0.66 s to compile)."""
    filed: list[list[tuple[int, int]]] = [[] for _ in range(task.n_facts)]
    free = 0
    for o, key in enumerate(task.key_preconditions()):
        am = task.add_mask[o]
        if not am:
            continue
        if key >= 0:
            filed[key].append((rt.pre_mask[o], am))
        else:
            free |= am

    def layers(state, filed=filed, free=free, gm=task.goal_mask, decode=rt.decode):
        out = [state]
        r = state
        fresh = state
        pending: list[tuple[int, int]] = []
        a = free
        while True:
            for f in decode(fresh):
                pending += filed[f]
            still = []
            keep = still.append
            for pair in pending:
                pm = pair[0]
                if (r & pm) == pm:
                    a |= pair[1]
                else:
                    keep(pair)
            pending = still
            n = r | a
            if n == r:
                return None
            out.append(n)
            if (n & gm) == gm:
                return out
            fresh = n & ~r
            r = n

    return layers


def layer_builder(task: GroundTask, rt: RelaxedTask, switch_after: int | None = None):
    """``layers(state)``: the relaxed layers (as ``relaxed_layers_function``),
    by whichever of the pending lists and the compiled relaxed step is faster
    on this task (the same layers either way; only the speed differs).

    The pending lists need no set-up, the tree must be compiled first.  So
    (``ocplan.search.rent``): pending lists until the time spent in them
    reaches ``TREE_RENT_FACTOR`` times the tree's estimated compilation time,
    then the tree is compiled and timed against the pending lists on the next
    ``CALIBRATION_STATES`` states; the faster one is kept.  The tree is
    1.5-15x faster per state on most tasks (satellite, miconic, oc paper-16),
    the pending lists 1.4x on some (logistics, grid).

    ``switch_after=N`` (for tests): the tree after the N-th call, no timing."""
    from ocplan.search.rent import rent_or_buy

    gm = task.goal_mask

    def tree_layers():
        step = relaxed_step_function(task, rt, compile_after=0)

        def by_tree(state, step=step, gm=gm):
            out = [state]
            r = state
            while (r & gm) != gm:
                n = r | step(r)
                if n == r:
                    return None
                out.append(n)
                r = n
            return out

        return by_tree

    rent = sum(rt.pre_count) * TREE_SECONDS_PER_LITERAL * TREE_RENT_FACTOR
    return rent_or_buy(lambda: relaxed_layers_function(task, rt), tree_layers, rent,
                       calibrate=CALIBRATION_STATES, after_calls=switch_after)


def _hmax_mask_function(task: GroundTask, rt: RelaxedTask):
    """hmax for unit costs: the number of relaxed layers until the goals hold,
    each layer one call of the compiled relaxed step on bitmasks."""

    def hmax_masks(state, step=relaxed_step_function(task, rt), gm=task.goal_mask):
        r = state
        d = 0
        while (r & gm) != gm:
            n = r | step(r)
            if n == r:
                return INF
            r = n
            d += 1
        return d

    return hmax_masks


def _hff_mask_functions(task: GroundTask, rt: RelaxedTask):
    """hFF for unit costs on bitmasks, as in FF: relaxed layers R0 = s, R1, ...
    until the goals hold, then the relaxed plan backwards, layer by layer: each
    open subgoal first reached at layer k gets an achiever applicable in R(k-1),
    whose preconditions become subgoals at their own first layers.
    Returns ``state -> (h, plan, preferred)``; preferred = the plan's operators
    chosen at layer 1 (their positive preconditions hold in the state)."""
    add_of: list[list[int]] = [[] for _ in range(task.n_facts)]
    for o, adds in enumerate(rt.adds):
        for a in adds:
            add_of[a].append(o)
    # Achievers with fewer preconditions first (a cheap stand-in for FF's difficulty).
    achievers = [tuple(sorted(x, key=lambda o: (rt.pre_count[o], o))) for x in add_of]

    def hff_masks(state, step=relaxed_step_function(task, rt), gm=task.goal_mask,
                  achievers=achievers, pre_mask=rt.pre_mask,
                  not_add=[~m for m in task.add_mask], INF=INF):
        if (state & gm) == gm:
            return 0, [], []
        layers = [state]
        r = state
        while True:
            n = r | step(r)
            if n == r:
                return INF, [], []
            layers.append(n)
            r = n
            if (r & gm) == gm:
                break
        top = len(layers) - 1
        new = [0] * (top + 1)
        subgoals = [0] * (top + 1)
        for k in range(1, top + 1):
            nk = layers[k] & ~layers[k - 1]
            new[k] = nk
            subgoals[k] = gm & nk
        plan: list[int] = []
        start = 0
        for k in range(top, 0, -1):
            goals = subgoals[k]
            start = len(plan)
            if not goals:
                continue
            below = layers[k - 1]
            pending = 0
            while goals:
                # The lowest open subgoal; its first achiever applicable below.
                for o in achievers[(goals & -goals).bit_length() - 1]:
                    pm = pre_mask[o]
                    if (below & pm) == pm:
                        break
                plan.append(o)
                goals &= not_add[o]  # o also achieves its other adds at this layer
                pending |= pm
            for j in range(1, k):
                x = pending & new[j]
                if x:
                    subgoals[j] |= x
        # Operators chosen at layer 1 are applicable (positive preconditions);
        # layer 1 is the last one processed, so they end the plan.
        return len(plan), plan, plan[start:]

    return hff_masks


# Achievers of a fact are grouped by a key precondition only when there are
# more than this many (gripper, logistics: 2-3 per fact, where grouping costs
# more than it skips; zenotravel 25, oc 290).
GROUP_ACHIEVERS_OVER = 12
GROUP_SIZE_AT_LEAST = 4  # ... and only when a group holds this many on average
SINGLES_AT_LEAST = 3  # one-precondition achievers per fact for their mask test


def _hff_difficulty_functions(task: GroundTask, rt: RelaxedTask):
    """As ``_hff_mask_functions``, but each subgoal's achiever is FF's: among the
    achievers applicable in R(k-1), the one of least difficulty (the sum of its
    preconditions' first layers); ties go to fewer preconditions, then to the
    lower operator id.

    A fact with many achievers has them grouped by their precondition needed
    by the fewest operators (as a rule one rarely reached): a group whose key
    fact is not in R(k-1) is skipped with one test.  On the paper's oc domain
    a fact has about 290 achievers in about 12 groups."""
    n_ops = len(rt.costs)
    key_pre = task.key_preconditions()
    # rank[o]: o's position in (precondition count, id) order, the tie-break.
    order = sorted(range(n_ops), key=lambda o: (rt.pre_count[o], o))
    rank = [0] * n_ops
    for i, o in enumerate(order):
        rank[o] = i
    achievers: list[list[int]] = [[] for _ in range(task.n_facts)]
    for o in order:
        for a in rt.adds[o]:
            achievers[a].append(o)
    # Per fact, either its achievers in rank order (``flat``), or, when it has
    # many, groups (key mask, members); achievers as (id, precondition mask).
    pre_mask = rt.pre_mask
    flat: list[tuple[tuple[int, int], ...] | None] = [None] * task.n_facts
    groups: list[tuple] = [()] * task.n_facts
    # Achievers with one precondition ("move from X"), when a fact has several:
    # the mask of their preconditions, and precondition -> the lowest such
    # achiever.  The applicable ones are then ``R(k-1) & mask``, and the least
    # difficult the precondition reached first: a few mask operations instead
    # of a test per achiever.  The others stay in ``flat``.
    single_mask = [0] * task.n_facts
    single_by_pre: list[dict[int, int] | None] = [None] * task.n_facts
    for fact, ops in enumerate(achievers):
        if len(ops) > GROUP_ACHIEVERS_OVER:
            grouped: dict[int, list[int]] = {}
            for o in ops:
                key = 1 << key_pre[o] if key_pre[o] >= 0 else 0
                grouped.setdefault(key, []).append(o)
            if len(grouped) * GROUP_SIZE_AT_LEAST <= len(ops):  # groups big enough to pay
                groups[fact] = tuple((key, tuple((o, pre_mask[o]) for o in ms))
                                     for key, ms in grouped.items())
                continue
        singles = [o for o in ops if rt.pre_count[o] == 1]
        if len(singles) >= SINGLES_AT_LEAST and rt.pre_count[ops[0]]:
            by_pre: dict[int, int] = {}
            for o in singles:  # ascending ids: the first is the lowest
                by_pre.setdefault(rt.pre[o][0], o)
            single_by_pre[fact] = by_pre
            single_mask[fact] = sum(1 << f for f in by_pre)
            ops = [o for o in ops if rt.pre_count[o] != 1]
        flat[fact] = tuple((o, pre_mask[o]) for o in ops)

    def hff_difficulty(state, build=layer_builder(task, rt), gm=task.goal_mask,
                       flat=flat, groups=groups, rank=rank, n_ops=n_ops,
                       single_mask=single_mask, single_by_pre=single_by_pre,
                       pre_mask=pre_mask, not_add=[~m for m in task.add_mask], INF=INF):
        if (state & gm) == gm:
            return 0, [], []
        layers = build(state)
        if layers is None:
            return INF, [], []
        top = len(layers) - 1
        new = [0] * (top + 1)
        subgoals = [0] * (top + 1)
        for k in range(1, top + 1):
            nk = layers[k] & ~layers[k - 1]
            new[k] = nk
            subgoals[k] = gm & nk
        # A precondition first reached at layer j is missing from layers 0..j-1,
        # so difficulty = sum over the layers below of the missing preconditions.
        missing = [~r for r in layers]
        plan: list[int] = []
        start = 0
        for k in range(top, 0, -1):
            goals = subgoals[k]
            start = len(plan)
            if not goals:
                continue
            below = layers[k - 1]
            pending = 0
            while goals:
                # The lowest open subgoal: its applicable achiever of least
                # (difficulty, rank).
                g = (goals & -goals).bit_length() - 1
                ach = flat[g]
                # Difficulty: the missing sets shrink layer by layer and every
                # precondition holds in R(k-1), so the sum stops at the first
                # layer holding them all, or once it cannot beat the best.
                if ach is not None:  # in rank order: the first of least difficulty
                    # The first applicable achiever wins unless a later one is
                    # less difficult; its difficulty is computed only when a
                    # second one turns up (most subgoals have one).
                    o = -1
                    best_d = -1
                    sm = single_mask[g]
                    if sm:
                        cand = below & sm
                        if cand:  # least difficult: the precondition reached first
                            best_d = 0
                            for layer in layers:
                                x = cand & layer
                                if x:
                                    break
                                best_d += 1
                            by_pre = single_by_pre[g]
                            o = by_pre[(x & -x).bit_length() - 1]
                            x &= x - 1
                            while x:  # several reached together: the lowest id
                                a = by_pre[(x & -x).bit_length() - 1]
                                if a < o:
                                    o = a
                                x &= x - 1
                            if not best_d:
                                ach = ()  # the rest rank higher: none can win
                    for a, pm in ach:
                        if (below & pm) == pm:
                            if o < 0:
                                o, first_pm = a, pm
                                continue
                            if best_d < 0:
                                best_d = 0
                                for m in missing:
                                    x = first_pm & m
                                    if not x:
                                        break
                                    best_d += x.bit_count()
                                if not best_d:
                                    break
                            d = 0
                            for m in missing:
                                x = pm & m
                                if not x:
                                    break
                                d += x.bit_count()
                                if d >= best_d:
                                    break
                            if d < best_d:
                                best_d, o = d, a
                                if not d:
                                    break
                else:
                    best_d = 1 << 30
                    best_rank = n_ops
                    for key, members in groups[g]:
                        if (below & key) != key:
                            continue
                        for a, pm in members:
                            if (below & pm) == pm:
                                d = 0
                                for m in missing:
                                    x = pm & m
                                    if not x:
                                        break
                                    d += x.bit_count()
                                    if d > best_d:
                                        break
                                if d < best_d or (d == best_d and rank[a] < best_rank):
                                    best_d, best_rank, o = d, rank[a], a
                                if not d:
                                    break  # later members rank higher: none cheaper
                plan.append(o)
                goals &= not_add[o]  # o also achieves its other adds at this layer
                pending |= pre_mask[o]
            for j in range(1, k):
                x = pending & new[j]
                if x:
                    subgoals[j] |= x
        # Operators chosen at layer 1 are applicable (positive preconditions);
        # layer 1 is the last one processed, so they end the plan.
        return len(plan), plan, plan[start:]

    return hff_difficulty


class HFFHeuristic(Heuristic):
    """hFF; its preferred operators are the relaxed plan's operators whose
    (positive) preconditions hold in the state.

    ``variant``:

    - "difficulty" (default for unit costs): FF's relaxed planning graph as
      bitmask layers, achievers of least difficulty (sum of precondition
      layers), as in FF;
    - "hadd" (default with action costs): hadd best supporters, as Fast
      Downward and pyperplan (a bucket queue for small integer costs);
    - "masks": the bitmask layers with the first applicable achiever (fastest
      per call, weakest guidance), "counters": layers with precondition counters.

    The layered variants count operators, so they are for unit costs only.
    Measured in eager GBFS (expansions): storage p06 difficulty 57, hadd 57,
    masks 1628; depot p03 685 / 232 / 2465; per call difficulty is 2-6x
    cheaper than hadd.
    """

    name = "hff"
    preferred_operators = True
    VARIANTS = ("masks", "difficulty", "counters", "hadd")

    def __init__(self, task: GroundTask, variant: str | None = None) -> None:
        super().__init__(task)
        task, owner = relaxed_view(task)
        rt = RelaxedTask(task)
        if variant is None:
            variant = "difficulty" if rt.unit_cost else "hadd"
        if variant not in self.VARIANTS:
            raise ValueError(f"unknown hFF variant {variant!r}")
        if variant != "hadd" and not rt.unit_cost:
            variant = "hadd"  # the layered variants count operators, not costs
        self.variant = variant
        if variant in ("masks", "difficulty"):
            full = (_hff_mask_functions if variant == "masks"
                    else _hff_difficulty_functions)(task, rt)

            def plan_fn(state, full=full):
                h, plan, _ = full(state)
                return h, plan

            def hff(state, full=full):
                return full(state)[0]

            def hff_preferred(state, full=full):
                h, _, preferred = full(state)
                return h, preferred
        else:
            if variant == "counters":
                plan_fn = _hff_unit_functions(rt)
            elif _bucket_ok(rt):
                plan_fn = _hff_bucket_functions(rt)
            else:
                plan_fn = _hff_functions(rt)

            def hff(state, plan_fn=plan_fn):
                return plan_fn(state)[0]

            def hff_preferred(state, plan_fn=plan_fn, pre_mask=rt.pre_mask):
                h, plan = plan_fn(state)
                return h, [o for o in plan if (state & pre_mask[o]) == pre_mask[o]]

        self.plan_function = plan_fn
        self.function = hff
        self.preferred_function = preferred_in_task(hff_preferred, owner)
