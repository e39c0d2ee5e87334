"""Relaxed planning graph layers as bitmasks, for unit-cost tasks.

R0 = the state, R(k+1) = R(k) | the add effects of every operator whose
positive preconditions hold in R(k), up to the first layer holding the goals.
Three ways to build a layer, with the same result:

* pending lists of operators filed under a key precondition
  (``relaxed_layers_function``);
* operator bitmasks (``operator_mask_layers_function``): per layer, the OR of
  the operators needing a missing fact, then one test per missing fact;
* one call of a compiled decision tree (``relaxed_step_function``,
  ``ocplan.search.decision_tree``), which must be compiled first.

Which one is fastest depends on the task (per state they are up to an order
of magnitude apart, each way round on some task of the IPC and satisficing
sets), so ``layer_builder`` times the first two against each other and rents
the tree (``ocplan.search.rent``).
"""
from __future__ import annotations

from ocplan.search.decision_tree import compile_tree
from ocplan.search.heuristics.base import INF, DeadEndMemory
from ocplan.search.heuristics.relaxed_task import RelaxedTask
from ocplan.search.rent import rent_or_buy
from ocplan.task.strips import GroundTask, bits

# Estimated seconds to compile the relaxed-step tree, per precondition literal
# (on the Xeon 1.6-19 us over 36 IPC and sat tasks, median 8:
# bench/results/tree-rent.md).
TREE_BUILD_SECONDS_PER_LITERAL = 8e-6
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
    first one holding the goal mask; when the goals are unreachable, up to the
    fixpoint (the last layer then lacks a goal: ``layer_builder`` turns that
    into None).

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
                return out  # the fixpoint: the goals are unreachable
            out.append(n)
            if (n & gm) == gm:
                return out
            fresh = n & ~r
            r = n

    return layers


def operator_mask_layers_function(task: GroundTask, rt: RelaxedTask):
    """``layers(state)`` as ``relaxed_layers_function``, from operator bitmasks:
    ``needs[f]`` is the mask of the operators with f as a precondition,
    ``achievers[f]`` of those adding it.  Per layer the operators not blocked
    by a missing fact are ``live & ~OR(needs[f] for missing f)``, and a missing
    fact is added when one of its achievers is among them.  A state costs two
    big-int operations per missing fact and layer and no Python loop over
    operators: the fastest of the three where there are a few thousand
    operators over a few hundred facts (data-network, termes, hiking, the
    paper's oc and hybrid tasks), the slowest on the small and on the biggest
    tasks (blocks, miconic; grid)."""
    n = task.n_facts
    needs = [0] * n
    achievers = [0] * n
    live = 0  # operators with add effects: the others add nothing to a layer
    for o, am in enumerate(task.add_mask):
        if not am:
            continue
        bit = 1 << o
        live |= bit
        for f in rt.pre[o]:
            needs[f] |= bit
        for f in bits(am):
            achievers[f] |= bit
    # Facts neither needed nor added change no layer: never listed as missing.
    relevant = 0
    for f in range(n):
        if needs[f] or achievers[f]:
            relevant |= 1 << f

    def layers(state, gm=task.goal_mask, needs=needs, achievers=achievers, live=live,
               relevant=relevant, decode=rt.decode):
        out = [state]
        r = state
        missing = decode(~state & relevant)
        while (r & gm) != gm:
            blocked = 0
            for f in missing:
                blocked |= needs[f]
            free = live & ~blocked
            a = 0
            still = []
            keep = still.append
            for f in missing:
                if achievers[f] & free:
                    a |= 1 << f
                else:
                    keep(f)
            if not a:
                return out  # the fixpoint: the goals are unreachable
            r |= a
            out.append(r)
            missing = still
        return out

    return layers


def layer_builder(task: GroundTask, rt: RelaxedTask, compile_after: int | None = None):
    """``layers(state)``: the relaxed layers up to the first one holding the
    goals, or None when they are unreachable, by whichever of the pending
    lists, the operator masks and the compiled relaxed step is fastest on this
    task (the same layers every way; only the speed differs), behind a memory
    of recent relaxed dead ends (``remember_dead_ends``).

    The pending lists and the operator masks take milliseconds to set up, the
    tree must be compiled first.  So (``ocplan.search.rent``): the first two
    are timed against each other on the first ``CALIBRATION_STATES`` states
    and the faster is kept; it runs until the time spent in it reaches
    ``TREE_RENT_FACTOR`` times the tree's estimated compilation time, then the
    tree is compiled and timed against it on the next ``CALIBRATION_STATES``
    states; the faster one is kept.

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
                    return out  # the fixpoint: the goals are unreachable
                out.append(n)
                r = n
            return out

        return by_tree

    rent = sum(rt.pre_count) * TREE_BUILD_SECONDS_PER_LITERAL * TREE_RENT_FACTOR
    # The layers depend on the operators' preconditions and adds and the goals
    # only: a task differing in its initial state reuses the choice at once.
    memo = ("layers", task.n_facts, tuple(rt.pre), tuple(task.add_mask), gm)

    def untreed():
        if compile_after is not None:  # fixed rules: the pending lists
            return relaxed_layers_function(task, rt)
        return rent_or_buy(lambda: relaxed_layers_function(task, rt),
                           lambda: operator_mask_layers_function(task, rt), 0.0,
                           calibrate=CALIBRATION_STATES, memo=("untreed",) + memo)

    return remember_dead_ends(rent_or_buy(untreed, tree_layers, rent,
                                          calibrate=CALIBRATION_STATES,
                                          compile_after=compile_after, memo=memo), gm)


def remember_dead_ends(layers, gm: int, size: int | None = None):
    """``layers`` (layers up to the goals or to the fixpoint) as None for the
    states whose goals are relaxed-unreachable, with a ``DeadEndMemory`` of
    ``size`` fixpoints in front."""
    memory = DeadEndMemory(size)

    def layered(state, layers=layers, gm=gm, knows=memory.knows, remember=memory.remember):
        if knows(state):
            return None
        out = layers(state)
        last = out[-1]
        if (last & gm) != gm:
            remember(last)
            return None
        return out

    return layered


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
