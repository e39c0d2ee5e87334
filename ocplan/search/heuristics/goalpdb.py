"""Goal patterns: pattern databases over groups of goal facts, added up under
a uniform cost partitioning (an admissible and consistent heuristic for
STRIPS tasks).

A pattern P is a set of facts; the projection of the task onto P keeps of
every state its facts in P and of every operator its preconditions and
effects in P.  The cheapest cost from a projected state to a projected goal
state (the pattern database, one exploration of the 2^|P| projected states)
never exceeds the real cost, and several patterns add up admissibly when each
operator's cost is shared out among the patterns whose facts it changes (here
in equal parts: uniform cost partitioning).  h is the sum, rounded up.

The patterns come from the goals, so that they follow the task's structure
and not its writing: goal facts that one operator adds together form a group
(the paper's stacking goals: a block's "on" facts and its orientation), and
each group's pattern adds the preconditions of the group's achievers that no
operator changes together with another group's goals (stacking: what is
under the block), up to ``MAX_PATTERN_FACTS`` facts.  A state costs one
mask and one dict look-up per pattern.  On 5-block hybrid stacking orbit A*
expands 2.6-3.1x fewer states with it than with the goal bound (``goalbound``)
where the optimal policy's cheap phase finishes; the policy takes it where it
says more than the bound in the initial state (``policy.GOAL_PATTERNS``).
"""
from __future__ import annotations

from heapq import heappop, heappush
from math import lcm

from ocplan.search.heuristics.base import INF, Heuristic
from ocplan.task.strips import GroundTask, bits, mask

# The largest pattern (facts) and the most work (projected states times
# projected operators) spent on one pattern database.
MAX_PATTERN_FACTS = 10
MAX_PATTERN_WORK = 1_000_000


def goal_groups(task: GroundTask) -> list[int]:
    """Masks of the positive goal facts (derived ones left out) that operators
    add together: two goals are in one group when some operator adds both.
    In ascending order of their lowest fact."""
    counted = task.goal_mask & ~mask(task.derived)
    goals = bits(counted)
    leader = {g: g for g in goals}

    def find(g: int) -> int:
        while leader[g] != g:
            leader[g] = leader[leader[g]]
            g = leader[g]
        return g

    for am in task.add_mask:
        both = bits(am & counted)
        for a, b in zip(both, both[1:]):
            ra, rb = find(a), find(b)
            if ra != rb:
                leader[max(ra, rb)] = min(ra, rb)
    groups: dict[int, int] = {}
    for g in goals:
        groups[find(g)] = groups.get(find(g), 0) | (1 << g)
    return [groups[r] for r in sorted(groups)]


def goal_patterns(task: GroundTask) -> list[int]:
    """One pattern per goal group that fits (see the module), as fact masks."""
    gm = task.goal_mask
    changed = 0  # facts some operator adds or deletes: the others never vary
    # with_goals[f]: the goal facts that operators changing f change too
    with_goals = [0] * task.n_facts
    for a, d in zip(task.add_mask, task.del_mask):
        t = a | d
        changed |= t
        if t & gm:
            for f in bits(t):
                with_goals[f] |= t & gm
    patterns = []
    for group in goal_groups(task):
        if group.bit_count() > MAX_PATTERN_FACTS:
            continue
        needed: dict[int, int] = {}  # precondition -> achievers of the group needing it
        for o, am in enumerate(task.add_mask):
            if am & group:
                for f in bits(task.pre_mask[o] & changed & ~gm):
                    needed[f] = needed.get(f, 0) + 1
        others = gm & ~group
        # Most needed first (ties: lower id); a fact changed together with
        # another group's goal would tie the two patterns' costs together.
        pattern = group
        for f in sorted(needed, key=lambda f: (-needed[f], f)):
            if pattern.bit_count() >= MAX_PATTERN_FACTS:
                break
            if not with_goals[f] & others:
                pattern |= 1 << f
        patterns.append(pattern)
    return patterns


def pattern_distances(task: GroundTask, pattern: int, cost: list[int]) -> dict[int, float] | None:
    """The pattern database of ``pattern`` under the operator costs ``cost``:
    (state & pattern) -> cheapest projected cost to a projected goal, for
    every projected state; None when it would take more than
    ``MAX_PATTERN_WORK``."""
    facts = bits(pattern)
    k = len(facts)
    position = {f: 1 << i for i, f in enumerate(facts)}

    def project(m: int) -> int:
        out = 0
        for f in bits(m & pattern):  # a few facts of the pattern at most
            out |= position[f]
        return out

    best: dict[tuple[int, int, int, int], int] = {}
    for o in range(len(task.operators)):
        if (task.add_mask[o] | task.del_mask[o]) & pattern:
            key = (project(task.pre_mask[o]), project(task.neg_mask[o]),
                   project(task.add_mask[o]), project(task.del_mask[o] & ~task.add_mask[o]))
            if key not in best or cost[o] < best[key]:
                best[key] = cost[o]
    n = 1 << k
    if n * max(1, len(best)) > MAX_PATTERN_WORK:
        return None
    back: list[list[tuple[int, int]]] = [[] for _ in range(n)]  # t -> (s, c) with s -> t
    for (pm, nm, am, dm), c in best.items():
        keep = ~dm
        for s in range(n):
            if (s & pm) == pm and not s & nm:
                t = (s & keep) | am
                if t != s:
                    back[t].append((s, c))
    goal = project(task.goal_mask)
    goal_neg = project(task.goal_neg_mask)
    dist = [INF] * n
    heap = []
    for s in range(n):
        if (s & goal) == goal and not s & goal_neg:
            dist[s] = 0
            heap.append((0, s))
    while heap:
        d, t = heappop(heap)
        if d > dist[t]:
            continue
        for s, c in back[t]:
            if d + c < dist[s]:
                dist[s] = d + c
                heappush(heap, (d + c, s))
    # Keyed by the real state's facts in the pattern: one mask per look-up.
    table = {}
    for s in range(n):
        key = 0
        for i, f in enumerate(facts):
            if s >> i & 1:
                key |= 1 << f
        table[key] = dist[s]
    return table


def _tables(task: GroundTask) -> tuple[tuple[tuple[int, dict], ...], int]:
    """(pattern, database) per goal pattern whose database fits, and the
    scale of the integer cost shares (the databases hold scaled costs)."""
    patterns = goal_patterns(task)
    touched = [sum(1 for p in patterns if (a | d) & p)
               for a, d in zip(task.add_mask, task.del_mask)]
    # Costs scaled by the lcm of the shares' denominators: integer shares.
    scale = lcm(*(t for t in touched if t > 1))
    share = [c * scale // t if t else 0 for c, t in zip(task.cost, touched)]
    tables = []
    for p in patterns:
        table = pattern_distances(task, p, share)
        if table is not None:
            tables.append((p, table))
    return tuple(tables), scale


class GoalPatternHeuristic(Heuristic):
    name = "goalpdb"
    admissible = True
    consistent = True

    def __init__(self, task: GroundTask) -> None:
        super().__init__(task)
        if task.is_adl:
            from ocplan.errors import UnsupportedFeature

            raise UnsupportedFeature(
                "the goalpdb heuristic does not handle conditional effects or derived "
                "predicates; use goalbound, hmax or blind for optimal search")
        # Built once per task (the optimal policy looks at h(init) before its
        # search builds the heuristic again).
        built = task.__dict__.get("_goal_pattern_tables")
        if built is None:
            built = task.__dict__["_goal_pattern_tables"] = _tables(task)
        pdbs, scale = built
        self.patterns = [p for p, _ in pdbs]
        self.scale = scale

        def goalpdb(state: int, pdbs=pdbs, scale=scale) -> float:
            total = 0
            for p, table in pdbs:
                total += table[state & p]
            if total == INF:
                return INF
            return -(-total // scale)

        self.function = goalpdb
