"""hFF: the cost of a relaxed plan (Hoffmann and Nebel 2001), with preferred
operators (the plan's operators applicable in the state).

Two ways to choose the plan (``HFFHeuristic(task, variant)``):

- "difficulty" (default for unit costs): FF's relaxed planning graph as
  bitmask layers (``ocplan.search.heuristics.layers``), achievers of least
  difficulty, as in FF;
- "hadd" (default with action costs): hadd best supporters, as Fast Downward
  and pyperplan (``ocplan.search.heuristics.dijkstra``).

The layered variant counts operators, so it is for unit costs only; per call
it is cheaper than the hadd one.  Its least-difficult achievers matter: the
first applicable achiever instead (a variant tried) costs many times the
expansions.
"""
from __future__ import annotations

from ocplan.search.heuristics.base import INF, Heuristic, preferred_in_task, relaxed_view
from ocplan.search.heuristics.dijkstra import relaxed_plan, sum_exploration
from ocplan.search.heuristics.layers import layer_builder
from ocplan.search.heuristics.negation import lifted, negation_view
from ocplan.search.heuristics.relaxed_task import RelaxedTask, applicable_in
from ocplan.task.strips import GroundTask


# Achievers of a fact are grouped by a key precondition only when there are
# more than this many (with a few per fact, grouping costs more than it skips).
GROUP_ACHIEVERS_OVER = 12
GROUP_SIZE_AT_LEAST = 4  # ... and only when a group holds this many on average
SINGLES_AT_LEAST = 3  # one-precondition achievers per fact for their mask test


def hff_difficulty_function(task: GroundTask, rt: RelaxedTask):
    """hFF for unit costs on bitmask layers, as in FF: relaxed layers R0 = s,
    R1, ... until the goals hold (``layer_builder``), then the relaxed plan
    backwards, layer by layer: each open subgoal first reached at layer k gets
    an achiever applicable in R(k-1), whose preconditions become subgoals at
    their own first layers.  The achiever is FF's: among those applicable in
    R(k-1), the one of least difficulty (the sum of its preconditions' first
    layers); ties go to fewer preconditions, then to the lower operator id.
    Returns ``state -> (h, plan, preferred)``; preferred = the plan's
    operators chosen at layer 1 (their positive preconditions hold in the state).

    A fact with many achievers has them grouped by their precondition needed
    by the fewest operators (as a rule one rarely reached): the groups whose
    key fact is in R(k-1) are read off one mask (``R(k-1) & key mask``), so the
    others cost nothing."""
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
    # many, groups by key fact: the mask of the keys (``group_keys``), key ->
    # members (``group_members``) and the members without preconditions
    # (``group_free``); achievers as (id, precondition mask).
    pre_mask = rt.pre_mask
    flat: list[tuple[tuple[int, int], ...] | None] = [None] * task.n_facts
    group_keys = [0] * task.n_facts
    group_members: list[dict[int, tuple] | None] = [None] * task.n_facts
    group_free: list[tuple] = [()] * task.n_facts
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
            for o in ops:  # key -1: no preconditions
                grouped.setdefault(key_pre[o], []).append(o)
            if len(grouped) * GROUP_SIZE_AT_LEAST <= len(ops):  # groups big enough to pay
                members = {key: tuple((o, pre_mask[o]) for o in ms)
                           for key, ms in grouped.items()}
                group_free[fact] = members.pop(-1, ())
                group_members[fact] = members
                group_keys[fact] = sum(1 << key for key in members)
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
                       flat=flat, group_keys=group_keys, group_members=group_members,
                       group_free=group_free, rank=rank, n_ops=n_ops,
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
                    keys = below & group_keys[g]
                    by_key = group_members[g]
                    members = group_free[g]
                    while True:  # the free members, then each group whose key is in R(k-1)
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
                        if not keys:
                            break
                        low = keys & -keys
                        members = by_key[low.bit_length() - 1]
                        keys ^= low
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
    """hFF; ``variant`` "difficulty" (unit costs) or "hadd" (see the module);
    ``plan_function``: ``state -> (h, relaxed plan operator ids)``.
    ``negation``: negative conditions as complement facts
    (``ocplan.search.heuristics.negation``); ``lifo``: the hadd variant's
    exploration takes facts of equal cost last in, first out
    (``dijkstra.bucket_exploration``)."""

    name = "hff"
    preferred_operators = True
    VARIANTS = ("difficulty", "hadd")

    def __init__(self, task: GroundTask, variant: str | None = None,
                 negation: bool = False, lifo: bool = False) -> None:
        super().__init__(task)
        lift = None
        if negation:  # negative conditions as complement facts (heuristics.negation)
            task, lift = negation_view(task)
        task, owner = relaxed_view(task)
        rt = RelaxedTask(task)
        if variant is None:
            variant = "difficulty" if rt.unit_cost else "hadd"
        if variant not in self.VARIANTS:
            raise ValueError(f"unknown hFF variant {variant!r}")
        if not rt.unit_cost:
            variant = "hadd"  # the layered variant counts operators, not costs
        self.variant = variant
        if variant == "difficulty":
            full = hff_difficulty_function(task, rt)

            def plan_fn(state, full=full):
                h, plan, _ = full(state)
                return h, plan

            def hff(state, full=full):
                return full(state)[0]

            def hff_preferred(state, full=full):
                h, _, preferred = full(state)
                return h, preferred
        else:
            plan_fn = sum_exploration(rt, relaxed_plan, lifo=lifo)

            def hff(state, plan_fn=plan_fn):
                return plan_fn(state)[0]

            def hff_preferred(state, plan_fn=plan_fn, pre_mask=rt.pre_mask):
                h, plan = plan_fn(state)
                return h, applicable_in(plan, state, pre_mask)

        self.plan_function = lifted(plan_fn, lift)
        self.function = lifted(hff, lift)
        self.preferred_function = lifted(preferred_in_task(hff_preferred, owner), lift)
