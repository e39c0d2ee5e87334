"""A* with orbit reduction: one state per orbit of the task's symmetry group.

The task comes from ``ocplan.search.symmetry.symmetric_instantiate``: its
``symmetry`` attribute gives, for every group element ``k``, a permutation of
the fact ids and of the operator ids.  Every state is stored as its canonical
representative, the smallest (as an int) of its images.  Symmetric states have
the same goal distance, so A* over representatives with an admissible
heuristic still proves optimality.

Images are cheap to get incrementally: for a state ``s`` and its images
``sigma_k(s)``, the images of the child ``t = apply(s, o)`` are
``apply(sigma_k(s), sigma_k(o))``, two int operations each.  ``s``'s own
images are computed once per expansion from per-byte lookup tables.

The plan is rebuilt from the real initial state: with ``pi`` the element that
maps the real state to the representative, the real operator of a step is
``pi^-1(o)``.  The rebuilt plan is replayed on the task before it is returned.
"""
from __future__ import annotations

from heapq import heappop, heappush

from ocplan.search.astar import F_SHIFT, SID_BITS, SID_MASK, astar_search
from ocplan.search.budget import CHECK_MASK, Budget, exhausted_status, finish
from ocplan.search.heuristics.base import INF, Heuristic
from ocplan.search.result import SearchResult, Status
from ocplan.search.space import StateRegistry, check_plan
from ocplan.search.successors import SuccessorGenerator
from ocplan.search.symmetry import TaskSymmetry
from ocplan.task.strips import GroundTask

# Per-byte image tables cost elements * bytes * 256 ints; above this many the
# images are built fact by fact instead.
MAX_TABLE_ENTRIES = 1 << 22


def _image_function(task: GroundTask, sym: TaskSymmetry):
    """A function ``state -> [sigma_k(state) for every k]``."""
    nbytes = max(1, (task.n_facts + 7) // 8)
    perms = sym.fact_perm
    if len(perms) * nbytes * 256 <= MAX_TABLE_ENTRIES:
        tables = []
        for perm in perms:
            per_byte = []
            for pos in range(nbytes):
                bit_images = [1 << perm[f] if f < len(perm) else 0
                              for f in range(8 * pos, 8 * pos + 8)]
                row = [0] * 256
                for byte in range(1, 256):
                    low = byte & -byte
                    row[byte] = row[byte ^ low] | bit_images[low.bit_length() - 1]
                per_byte.append(tuple(row))
            tables.append(tuple(per_byte))
        getitem = tuple.__getitem__

        def images(state: int) -> list[int]:
            b = state.to_bytes(nbytes, "little")
            return [sum(map(getitem, t, b)) for t in tables]

        return images

    from ocplan.search.heuristics.base import make_decoder

    decode = make_decoder(task.n_facts)
    bit_of = [tuple(1 << f for f in perm) for perm in perms]

    def images_large(state: int) -> list[int]:
        fs = decode(state)
        return [sum(map(b.__getitem__, fs)) for b in bit_of]

    return images_large


def orbit_astar_search(task: GroundTask, heuristic: Heuristic, budget: Budget,
                       successors: SuccessorGenerator | None = None) -> SearchResult:
    """A* (weight 1) over orbits; plain A* when the task carries no symmetry."""
    sym: TaskSymmetry | None = getattr(task, "symmetry", None)
    info = dict(getattr(task, "symmetry_info", None) or {"symmetry_group": 1})
    if sym is None or sym.size <= 1:
        result = astar_search(task, heuristic, budget, 1.0, successors)
        result.stats.extra.update(info)
        return result
    succ = (successors or SuccessorGenerator(task)).function
    h = heuristic.function
    safe = heuristic.safe_dead_ends
    keep = [~d for d in task.del_mask]
    adds = task.add_mask
    cost = task.cost
    # KEEP[o][k], ADD[o][k]: the masks of sigma_k(o), operator-major for the loop.
    keep_rows = [list(map(keep.__getitem__, perm)) for perm in sym.op_perm]
    add_rows = [list(map(adds.__getitem__, perm)) for perm in sym.op_perm]
    KEEP = list(zip(*keep_rows))
    ADD = list(zip(*add_rows))
    del keep_rows, add_rows
    images = _image_function(task, sym)
    gm, gn = task.goal_mask, task.goal_neg_mask
    optimal = Status.SOLVED_OPTIMALLY if heuristic.admissible else Status.SOLVED

    root = min(images(task.init))
    reg = StateRegistry(root)
    index, states, g, parent, via = reg.index, reg.states, reg.g, reg.parent, reg.via
    index_get = index.get
    h0 = h(root)
    hv = [h0]
    closed = bytearray(1)
    evaluated = 1
    expanded = generated = reopened = dead = 0
    info["symmetry_group"] = sym.size

    def done(status: Status, sid: int | None) -> SearchResult:
        ops = None if sid is None else _real_plan(task, sym, reg, sid)
        return finish(task, budget, status, ops, expanded, generated, evaluated, len(states),
                      reopened, dead_ends=dead, initial_h=h0, **info)

    if h0 == INF:
        return done(exhausted_status(0 if safe else 1), None)
    open_list = [(h0 << F_SHIFT) | (h0 << SID_BITS)]
    check = budget.check
    while open_list:
        key = heappop(open_list)
        sid = key & SID_MASK
        gs = g[sid]
        hs = hv[sid]
        if key >> F_SHIFT != gs + hs:
            continue  # stale
        s = states[sid]
        if (s & gm) == gm and not (s & gn):
            return done(optimal, sid)
        if closed[sid]:
            reopened += 1
        closed[sid] = 1
        expanded += 1
        if not expanded & CHECK_MASK:
            limit = check(expanded, generated, evaluated, len(states))
            if limit is not None:
                return done(limit, None)
        ops = succ(s)
        generated += len(ops)
        imgs = images(s)
        for o in ops:
            t = min([(x & k) | a for x, k, a in zip(imgs, KEEP[o], ADD[o])])
            ng = gs + cost[o]
            tid = index_get(t)
            if tid is None:
                ht = h(t)
                evaluated += 1
                tid = len(states)
                index[t] = tid
                states.append(t)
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
                heappush(open_list, ((ng + ht) << F_SHIFT) | (ht << SID_BITS) | tid)
    return done(exhausted_status(0 if safe else dead), None)


def _real_plan(task: GroundTask, sym: TaskSymmetry, reg: StateRegistry, sid: int) -> list[int]:
    """The operators of a real plan along the representatives' path to ``sid``."""
    canon_ops = reg.operator_path(sid)
    path = [sid]
    while reg.parent[path[-1]] >= 0:
        path.append(reg.parent[path[-1]])
    path.reverse()
    real = task.init
    rep, pi = sym.canonical(real)
    if rep != reg.states[path[0]]:
        raise RuntimeError("orbit search: the initial state does not map to the root")
    plan = []
    for o, nxt in zip(canon_ops, path[1:]):
        real_op = sym.op_perm[sym.inverse[pi]][o]
        if not task.applicable(real, real_op):
            raise RuntimeError(f"orbit search: rebuilt step {len(plan) + 1} is not applicable")
        real = task.apply(real, real_op)
        plan.append(real_op)
        rep, pi = sym.canonical(real)
        if rep != reg.states[nxt]:
            raise RuntimeError(f"orbit search: rebuilt step {len(plan)} leaves the orbit")
    if not check_plan(task, plan):
        raise RuntimeError("orbit search: the rebuilt plan does not reach the goal")
    return plan
