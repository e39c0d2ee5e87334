"""Relaxed planning graph layers as bitmasks, for unit-cost tasks.

R0 = the state, R(k+1) = R(k) | the add effects of every operator whose
positive preconditions hold in R(k), up to the first layer holding the goals.
Two ways to build a layer: pending lists of operators filed under a key
precondition (no set-up), or one call of a compiled decision tree
(``relaxed_step_function``, ``ocplan.search.decision_tree``).  Which one is
faster depends on the task, so ``layer_builder`` starts with the pending
lists and rents the tree (``ocplan.search.rent``).
"""
from __future__ import annotations

from ocplan.search.decision_tree import compile_tree
from ocplan.search.heuristics.base import INF
from ocplan.search.heuristics.relaxed_task import RelaxedTask
from ocplan.search.rent import rent_or_buy
from ocplan.task.strips import GroundTask

# Estimated seconds to compile the relaxed-step tree, per precondition literal
# (it varies with the task by a factor of about 4 either way).
TREE_BUILD_SECONDS_PER_LITERAL = 4e-6
# The pending lists run until they have cost this many times the tree's
# estimated compilation: the tree saves only part of their time per state, so
# it pays off only if enough states follow.
TREE_RENT_FACTOR = 2.0
CALIBRATION_STATES = 16  # states layered both ways before the tree is kept or dropped
# A subtree of the relaxed-step tree with this many operators is skipped when
# all of their adds are in the layer already (one big-int test): late layers
# hold most facts, so most of the tree adds nothing new (4-block hybrid
# stacking: about 20 % less search time; 4 to 32 measured about the same).
GUARD_AT_LEAST = 16


def _filed_by_key(task: GroundTask, rt: RelaxedTask):
    """Operators with add effects as ``(pre mask, add mask)``, each filed under
    its key precondition (needed by the fewest operators, as a rule a rarely
    true fact); and the union of the adds of those without preconditions."""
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
    return filed, free


def relaxed_step_function(task: GroundTask, rt: RelaxedTask, compile_after: int | None = None):
    """``step(R)``: the union of the add effects of all operators whose positive
    preconditions hold in the fact set ``R`` (a bitmask), as one compiled
    decision tree whose leaves OR precomputed constants.  Only ``R | step(R)``
    is defined: the tree may leave out adds that are in ``R`` already
    (``GUARD_AT_LEAST``).

    As the successor generator: an operator index (each operator filed under
    its key precondition) answers until it has cost the tree's estimated
    compilation (``ocplan.search.rent``); ``compile_after=N``: compile after
    the N-th call instead (0: at once)."""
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

    def guard(ops: list[int]) -> str | None:
        if len(ops) < GUARD_AT_LEAST:
            return None
        union = 0
        for o in ops:
            union |= add_mask[o]
        return f"absent & {union}"

    def compiled():
        return compile_tree("relaxed_adds", lits, task.n_facts, ["a = 0", "absent = ~state"],
                            leaf, deep, "a", guard=guard)[1]

    def index():
        filed, free = _filed_by_key(task, rt)

        def indexed(state, filed=filed, free=free, decode=rt.decode):
            a = free
            for f in decode(state):
                for pm, am in filed[f]:
                    if (state & pm) == pm:
                        a |= am
            return a

        return indexed

    return rent_or_buy(index, compiled, sum(rt.pre_count) * TREE_BUILD_SECONDS_PER_LITERAL,
                       compile_after=compile_after)


def relaxed_layers_function(task: GroundTask, rt: RelaxedTask):
    """``layers(state)``: the relaxed layers R0 = state, R1, ... up to the
    first one holding the goal mask, or None when the goals are unreachable.

    Without a tree: an operator joins a pending list when its filed fact is
    reached and leaves it once it fires, so each layer checks only operators
    not fired yet."""
    filed, free = _filed_by_key(task, rt)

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


def layer_builder(task: GroundTask, rt: RelaxedTask, compile_after: int | None = None):
    """``layers(state)``: the relaxed layers (as ``relaxed_layers_function``),
    by whichever of the pending lists and the compiled relaxed step is faster
    on this task (the same layers either way; only the speed differs).

    The pending lists need no set-up, the tree must be compiled first.  So
    (``ocplan.search.rent``): pending lists until the time spent in them
    reaches ``TREE_RENT_FACTOR`` times the tree's estimated compilation time,
    then the tree is compiled and timed against the pending lists on the next
    ``CALIBRATION_STATES`` states; the faster one is kept (the tree on most
    tasks, the pending lists on some).

    ``compile_after=N`` (for tests): the tree after the N-th call, no timing."""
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

    rent = sum(rt.pre_count) * TREE_BUILD_SECONDS_PER_LITERAL * TREE_RENT_FACTOR
    # The layers depend on the operators' preconditions and adds and the goals
    # only: a task differing in its initial state reuses the choice at once.
    memo = ("layers", task.n_facts, tuple(rt.pre), tuple(task.add_mask), gm)
    return rent_or_buy(lambda: relaxed_layers_function(task, rt), tree_layers, rent,
                       calibrate=CALIBRATION_STATES, compile_after=compile_after, memo=memo)


def hmax_layers_function(task: GroundTask, rt: RelaxedTask):
    """hmax for unit costs: the number of relaxed layers until the goals hold,
    each layer one call of the relaxed step."""

    def hmax_layers(state, step=relaxed_step_function(task, rt), gm=task.goal_mask):
        r = state
        d = 0
        while (r & gm) != gm:
            n = r | step(r)
            if n == r:
                return INF
            r = n
            d += 1
        return d

    return hmax_layers
