"""A* with orbit reduction: one state per orbit of the task's symmetry group.

The task comes from ``ocplan.search.symmetry.symmetric_instantiate``: its
``symmetry`` field gives, for every group element ``k``, a permutation of
the fact ids and of the operator ids.  Symmetric states have the same goal
distance, so A* that keeps one state per orbit, with an admissible heuristic,
still proves optimality.

Each open state carries all its images side by side in one wide int (image
``k`` in bytes ``k*nb .. (k+1)*nb``).  The images of a child follow from the
parent's with two int operations, because
``sigma_k(apply(s, o)) = apply(sigma_k(s), sigma_k(o))``: the wide masks of
every operator (``sigma_k(o)``'s masks side by side) are built once.  The
index maps every image of every stored state to the state's id, so a child is
looked up as it is, in one dict probe, and only a new child's images are
computed.  The index holds as many entries as the stored orbits have real
states: no more than plain A* would store to explore them.

``--optimal`` runs it through ``ocplan.search.policy.solve_optimal`` (A* on a
task with symmetry dispatches here: ``ocplan.search.registry``).

The plan is rebuilt from the real initial state, step by step: from the real
state, the first applicable operator of the right cost whose result lies in the
next stored state's orbit.  The rebuilt plan is replayed on the task before it
is returned.
"""
from __future__ import annotations

from heapq import heappop, heappush
from itertools import repeat

from ocplan.search.astar import F_SHIFT, astar_search
from ocplan.search.budget import CHECK_MASK, EVAL_CHECK_MASK, Budget, exhausted_status, finish
from ocplan.search.heuristics.base import INF, Heuristic
from ocplan.search.result import SearchResult, Status
from ocplan.search.space import SID_BITS, SID_MASK, check_plan
from ocplan.search.successors import SuccessorGenerator
from ocplan.search.symmetry import TaskSymmetry
from ocplan.task.strips import GroundTask

# An open state holds group-size * fact-bytes bytes of images, and every
# operator two masks that wide; larger groups are cut down to a subgroup.
MAX_IMAGE_BYTES = 4096


class _WideLayout:
    """Where image k of a state lives in the wide int, and the wide operator masks."""

    def __init__(self, task: GroundTask, sym: TaskSymmetry) -> None:
        self.n_facts = n = task.n_facts
        self.nbytes = nb = max(1, (n + 7) // 8)
        self.size = k = sym.size
        self.total_bytes = k * nb
        self.low = (1 << n) - 1
        self.slices = tuple(slice(i * nb, (i + 1) * nb) for i in range(k))
        low = self.low
        dels = [list(map(task.del_mask.__getitem__, perm)) for perm in sym.op_perm]
        adds = [list(map(task.add_mask.__getitem__, perm)) for perm in sym.op_perm]
        self.keep = [self._join([~d & low for d in row]) for row in zip(*dels)]
        self.add = [self._join(row) for row in zip(*adds)]
        self._sym = sym

    def _join(self, images) -> int:
        """Narrow ints side by side (through bytes: linear, unlike summing shifts)."""
        nb = self.nbytes
        return int.from_bytes(b"".join([x.to_bytes(nb, "little") for x in images]), "little")

    def widen(self, state: int) -> int:
        sym = self._sym
        return self._join([sym.apply_to_state(i, state) for i in range(self.size)])


def orbit_astar_search(task: GroundTask, heuristic: Heuristic, budget: Budget,
                       successors: SuccessorGenerator | None = None) -> SearchResult:
    """A* (weight 1) over orbits; plain A* when the task carries no symmetry."""
    sym: TaskSymmetry | None = task.symmetry
    info = dict(task.symmetry_info or {"symmetry_group": 1})
    if sym is None or sym.size <= 1:
        result = astar_search(task, heuristic, budget, 1.0, successors)
        result.stats.extra.update(info)
        return result
    if sym.size * max(1, (task.n_facts + 7) // 8) > MAX_IMAGE_BYTES:
        sym = sym.subgroup(max(1, MAX_IMAGE_BYTES // max(1, (task.n_facts + 7) // 8)))
        info["symmetry_note"] = info.get("symmetry_note", "") + f"; subgroup {sym.size} used"
    succ = (successors or SuccessorGenerator(task)).function
    h = heuristic.function
    safe = heuristic.safe_dead_ends
    cost = task.cost
    layout = _WideLayout(task, sym)
    KEEP, ADD, SLICES, LOW = layout.keep, layout.add, layout.slices, layout.low
    WIDE_BYTES = layout.total_bytes
    gm, gn = task.goal_mask, task.goal_neg_mask
    optimal = Status.SOLVED_OPTIMALLY if heuristic.admissible else Status.SOLVED

    keep = [~d for d in task.del_mask]
    adds = task.add_mask
    from_bytes = int.from_bytes
    little = repeat("little")
    # index: every image of every stored state -> its id, so a child is looked
    # up as it is, in one probe.  Its size is the number of real states the
    # stored orbits cover: no more than plain A* would store for them.
    wide: list[int | None] = [layout.widen(task.init)]  # all images; None once expanded
    b = wide[0].to_bytes(WIDE_BYTES, "little")
    index = dict(zip(map(from_bytes, map(b.__getitem__, SLICES), little), repeat(0)))
    g, parent, via = [0], [-1], [-1]
    index_get = index.get
    h0 = h(task.init)
    hv = [h0]
    closed = bytearray(1)
    evaluated = 1
    expanded = generated = reopened = dead = 0
    info["symmetry_group"] = sym.size

    def done(status: Status, sid: int | None) -> SearchResult:
        ops = None if sid is None else _real_plan(task, succ, index, parent, via, sid)
        return finish(task, budget, status, ops, expanded, generated, evaluated, len(g),
                      reopened, dead_ends=dead, initial_h=h0, real_states=len(index), **info)

    if h0 == INF:
        return done(exhausted_status(0 if safe else 1), None)
    open_list = [(h0 << F_SHIFT) | (h0 << SID_BITS)]
    check = budget.check
    timed_out = budget.timed_out
    while open_list:
        key = heappop(open_list)
        sid = key & SID_MASK
        gs = g[sid]
        hs = hv[sid]
        if key >> F_SHIFT != gs + hs:
            continue  # stale
        w = wide[sid]
        s = w & LOW
        if (s & gm) == gm and not (s & gn):
            return done(optimal, sid)
        if closed[sid]:
            reopened += 1
        closed[sid] = 1
        wide[sid] = None  # a reopened state gets its images back from the new parent
        expanded += 1
        if not expanded & CHECK_MASK:
            # the state limit counts real states: the index is what memory holds
            limit = check(expanded, generated, evaluated, len(index))
            if limit is not None:
                info["f_reached"] = gs + hs  # g + h of the state being expanded
                return done(limit, None)
        ops = succ(s)
        generated += len(ops)
        for o in ops:
            t = (s & keep[o]) | adds[o]
            tid = index_get(t)
            ng = gs + cost[o]
            if tid is None:
                wt = (w & KEEP[o]) | ADD[o]
                b = wt.to_bytes(WIDE_BYTES, "little")
                tid = len(g)
                index.update(zip(map(from_bytes, map(b.__getitem__, SLICES), little),
                                 repeat(tid)))
                ht = h(t)
                evaluated += 1
                if not evaluated & EVAL_CHECK_MASK and timed_out():
                    return done(Status.TIMEOUT, None)
                wide.append(wt)
                g.append(ng)
                parent.append(sid)
                via.append(o)
                hv.append(ht)
                closed.append(0)
                if ht == INF:
                    dead += 1
                    continue
                heappush(open_list, ((ng + ht) << F_SHIFT) | (ht << SID_BITS) | tid)
            elif ng < g[tid]:
                ht = hv[tid]
                if ht == INF:
                    continue
                g[tid] = ng
                parent[tid] = sid
                via[tid] = o
                wide[tid] = (w & KEEP[o]) | ADD[o]  # images of the member just reached
                heappush(open_list, ((ng + ht) << F_SHIFT) | (ht << SID_BITS) | tid)
    return done(exhausted_status(0 if safe else dead), None)


def _real_plan(task: GroundTask, succ, index: dict[int, int], parent: list[int],
               via: list[int], sid: int) -> list[int]:
    """A real plan along the stored path to ``sid``: from the real state, take the
    first applicable operator of the stored step's cost that lands in the next
    stored state's orbit (one exists: the stored step's image).  ``index`` maps
    every image of a stored state to its id."""
    path = [sid]
    while parent[path[-1]] >= 0:
        path.append(parent[path[-1]])
    path.reverse()
    real = task.init
    plan: list[int] = []
    for nxt in path[1:]:
        want = task.cost[via[nxt]]
        for o in succ(real):
            if task.cost[o] == want and index.get(task.apply(real, o)) == nxt:
                break
        else:
            raise RuntimeError(f"orbit search: no real step {len(plan) + 1} into the stored orbit")
        plan.append(o)
        real = task.apply(real, o)
    if not check_plan(task, plan):
        raise RuntimeError("orbit search: the rebuilt plan does not reach the goal")
    return plan
