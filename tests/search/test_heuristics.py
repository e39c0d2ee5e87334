import math

import pytest

from ocplan.search.heuristics import (
    BlindHeuristic, GoalCountHeuristic, HAddHeuristic, HFFHeuristic, HMaxHeuristic,
    LMCutHeuristic,
)
from ocplan.search.heuristics.base import make_decoder
from ocplan.task.strips import bits

from search_hff_reference import CountersHFF
from search_randomtasks import random_task
from search_reference import optimal_cost, reachable_states
from search_toytasks import (
    detour_task, door_task, relaxed_solvable_unsolvable_task, relaxed_unreachable_task,
    zero_cost_task,
)

ALL = [BlindHeuristic, GoalCountHeuristic, HMaxHeuristic, HAddHeuristic, HFFHeuristic,
       LMCutHeuristic]
ADMISSIBLE = [BlindHeuristic, HMaxHeuristic, LMCutHeuristic]


def test_declared_properties():
    assert [h.name for h in ALL] == ["blind", "goalcount", "hmax", "hadd", "hff", "lmcut"]
    assert {h for h in ALL if h.admissible} == set(ADMISSIBLE)
    assert {h for h in ALL if h.preferred_operators} == {HFFHeuristic, HAddHeuristic}


@pytest.mark.parametrize("unit,expected", [
    (False, {"blind": 1, "goalcount": 2, "hmax": 2, "hadd": 4, "hff": 3, "lmcut": 3}),
    (True, {"blind": 1, "goalcount": 2, "hmax": 2, "hadd": 3, "hff": 3, "lmcut": 3}),
])
def test_pinned_values_on_the_detour_task(unit, expected):
    task = detour_task(unit=unit)
    got = {h.name: h(task)(task.init) for h in ALL}
    assert got == expected


def test_hff_relaxed_plan_and_preferred_operators():
    task = detour_task(unit=False)
    hff = HFFHeuristic(task)
    h, plan = hff.plan_function(task.init)
    assert h == 3 and sorted(plan) == [0, 1, 3]  # move a-b, move b-c, work b
    h, preferred = hff.preferred_function(task.init)
    assert h == 3 and preferred == [0]  # only move a-b is applicable


def test_goal_states_get_zero():
    task = detour_task()
    goal_state = 0b1100
    for h in ALL:
        assert h(task)(goal_state) == 0, h.name


def test_relaxed_unreachable_goal_is_infinite_for_relaxation_heuristics():
    task = relaxed_unreachable_task()
    for h in (HMaxHeuristic, HAddHeuristic, HFFHeuristic, LMCutHeuristic):
        assert h(task)(task.init) == math.inf, h.name
    assert HFFHeuristic(task).preferred_function(task.init)[0] == math.inf
    # Negative preconditions are ignored by the relaxation: finite here.
    trap = relaxed_solvable_unsolvable_task()
    assert HMaxHeuristic(trap)(trap.init) == 2


def test_negative_goal_and_preconditions_are_ignored_soundly():
    task = door_task()
    hstar = optimal_cost(task)
    assert hstar == 4
    for h in ADMISSIBLE:
        assert h(task)(task.init) <= hstar


def test_zero_cost_operators():
    task = zero_cost_task()
    assert HMaxHeuristic(task)(task.init) == 2
    assert LMCutHeuristic(task)(task.init) == 2
    assert HAddHeuristic(task)(task.init) == 2
    assert HFFHeuristic(task)(task.init) == 2


@pytest.mark.parametrize("seed", range(60))
@pytest.mark.parametrize("costs", [False, True])
def test_admissible_heuristics_never_exceed_the_optimal_cost(seed, costs):
    task = random_task(seed, n_facts=7, n_ops=14, costs=costs, zero_costs=costs)
    hs = {cls.name: cls(task) for cls in ALL}
    for s in reachable_states(task):
        hstar = optimal_cost(task, s)
        values = {name: h(s) for name, h in hs.items()}
        if hstar is None:
            continue
        for cls in ADMISSIBLE:
            assert values[cls.name] <= hstar, (cls.name, s)
        # LM-cut dominates hmax; the relaxation heuristics agree on dead ends.
        assert values["lmcut"] >= values["hmax"]
        assert values["hadd"] >= values["hmax"]
        if costs:  # hFF with hadd supporters (the non-layered variant) <= hadd
            assert values["hff"] <= values["hadd"]
    for s in reachable_states(task):
        finite = [hs[n](s) < math.inf for n in ("hmax", "hadd", "hff", "lmcut")]
        assert len(set(finite)) == 1
        if not finite[0]:
            assert optimal_cost(task, s) is None  # dead ends are true dead ends


def test_layered_and_dijkstra_hff_agree_on_dead_ends_and_goal_zero():
    for seed in range(20):
        task = random_task(seed, n_facts=7, n_ops=14)
        layered, general = CountersHFF(task), HFFHeuristic(task, "hadd")
        for s in reachable_states(task):
            a, b = layered(s), general(s)
            assert (a == math.inf) == (b == math.inf)
            assert (a == 0) == (b == 0)


@pytest.mark.parametrize("n", [1, 7, 8, 9, 64, 300, 2100, 2300])
def test_decoder_matches_bits(n):
    import random

    rng = random.Random(n)
    decode = make_decoder(n)
    for _ in range(20):
        s = rng.getrandbits(n)
        assert decode(s) == bits(s)
    assert decode(0) == []


def test_bitmask_hmax_equals_dijkstra_hmax_on_unit_costs():
    from ocplan.search.heuristics.dijkstra import hmax_value
    from ocplan.search.heuristics.relaxed_task import RelaxedTask
    from search_dijkstra_reference import heap_exploration

    for seed in range(30):
        task = random_task(seed, n_facts=8, n_ops=16)
        masks = HMaxHeuristic(task)
        dijkstra = heap_exploration(RelaxedTask(task), hmax_value, "max", supporters=False)
        for s in reachable_states(task):
            assert masks(s) == dijkstra(s)


@pytest.mark.parametrize("variant", HFFHeuristic.VARIANTS + ("counters",))
def test_hff_variants_give_valid_relaxed_plans(variant):
    """Every variant's relaxed plan (the reference's too), applied in the
    relaxation from the state in some order, reaches the goal; preferred
    operators are applicable."""
    for seed in range(30):
        task = random_task(seed, n_facts=8, n_ops=16)
        hff = CountersHFF(task) if variant == "counters" else HFFHeuristic(task, variant)
        for s in reachable_states(task):
            h, plan = hff.plan_function(s)
            if h == math.inf:
                continue
            assert h == len(plan) == len(set(plan))
            reached, todo = s, set(plan)
            progress = True
            while todo and progress:
                progress = False
                for o in sorted(todo):
                    if (reached & task.pre_mask[o]) == task.pre_mask[o]:
                        reached |= task.add_mask[o]
                        todo.discard(o)
                        progress = True
            assert not todo and (reached & task.goal_mask) == task.goal_mask
            _, preferred = hff.preferred_function(s)
            assert set(preferred) <= set(plan)
            assert all((s & task.pre_mask[o]) == task.pre_mask[o] for o in preferred)


def test_hff_bucket_queue_overflow_to_heap():
    """hadd values grow like 2**i on the binary counter: costs past the bucket
    range go through the overflow heap and still give a valid relaxed plan."""
    from search_toytasks import counter_task

    task = counter_task(14)
    hff = HFFHeuristic(task)
    h, plan = hff.plan_function(task.init)
    assert h == len(plan) and 14 <= h < math.inf
    assert HAddHeuristic(task)(task.init) > 1024  # past the buckets
    reached, todo = task.init, set(plan)
    while todo:
        ready = [o for o in todo if (reached & task.pre_mask[o]) == task.pre_mask[o]]
        assert ready
        for o in ready:
            reached |= task.add_mask[o]
            todo.discard(o)
    assert (reached & task.goal_mask) == task.goal_mask


@pytest.mark.parametrize("guard_at_least", [1, 3, 16, 1 << 30])
def test_compiled_relaxed_step_equals_scanning(guard_at_least, monkeypatch):
    """The step's new facts are the scan's, with subtrees whose adds all hold
    already skipped (guards on subtrees of 1, 3, 16 operators, or none)."""
    from ocplan.search.heuristics import layers
    from ocplan.search.heuristics.layers import relaxed_step_function
    from ocplan.search.heuristics.relaxed_task import RelaxedTask

    monkeypatch.setattr(layers, "GUARD_AT_LEAST", guard_at_least)
    for seed in range(20):
        task = random_task(seed, n_facts=9, n_ops=25)
        rt = RelaxedTask(task)
        compiled = relaxed_step_function(task, rt, compile_after=1)
        indexed = relaxed_step_function(task, rt, compile_after=1 << 30)  # never compiles
        skipped = False
        for s in range(1 << 9):
            expected = 0
            for o in range(len(task.operators)):
                if (s & task.pre_mask[o]) == task.pre_mask[o]:
                    expected |= task.add_mask[o]
            assert compiled(s) | s == expected | s
            assert compiled(s) & ~expected == 0  # nothing but applicable operators' adds
            skipped |= compiled(s) != expected
            assert indexed(s) == expected
        if guard_at_least == 1 << 30:
            assert not skipped


@pytest.mark.parametrize("seed", range(40))
@pytest.mark.parametrize("costs", [False, True])
def test_bucket_hadd_equals_the_heap_hadd(seed, costs):
    from ocplan.search.heuristics.dijkstra import hadd_value
    from ocplan.search.heuristics.relaxed_task import RelaxedTask
    from search_dijkstra_reference import heap_exploration

    task = random_task(seed, n_facts=8, n_ops=18, costs=costs, zero_costs=costs)
    fast = HAddHeuristic(task)
    heap = heap_exploration(RelaxedTask(task), hadd_value, "sum", supporters=False)
    for s in reachable_states(task):
        assert fast(s) == heap(s), s
        h, preferred = fast.preferred_function(s)
        assert h == heap(s)
        # Preferred operators: relaxed-plan operators applicable (positive conditions).
        for o in preferred:
            assert (s & task.pre_mask[o]) == task.pre_mask[o]
        if h == math.inf:
            assert not preferred


@pytest.mark.parametrize("seed", [1, 4, 6, 7, 8, 9, 10, 13, 17, 19])
@pytest.mark.parametrize("queue", ["fifo", "lifo", "heap"])
def test_explorations_behind_the_dead_end_memory_equal_the_reference(seed, queue, monkeypatch):
    """hadd and hFF's relaxed plans through ``sum_exploration`` (which
    remembers relaxed dead ends) equal the same exploration without a memory
    on every state, in a shuffled order twice over, with memories of 1 and 32
    fixpoints, and hadd equals the reference exploration's; and the memory
    does answer some dead ends."""
    import random

    from ocplan.search.heuristics import base
    from ocplan.search.heuristics import dijkstra as dj
    from ocplan.search.heuristics.relaxed_task import RelaxedTask
    from search_dijkstra_reference import heap_exploration

    task = random_task(seed, n_facts=9, n_ops=12)
    if queue == "heap":
        task = task.replace(operators=tuple(o.replace(cost=o.cost * 300)
                                            for o in task.operators))
    rt = RelaxedTask(task)
    assert dj.small_costs(rt) == (queue != "heap")
    gm = task.goal_mask
    states = [s for s in range(1 << 9) if (s & gm) != gm]
    random.Random(seed).shuffle(states)
    calls = []
    original = base.DeadEndMemory.knows

    def counted(self, state):
        known = original(self, state)
        calls.append(known)
        return known

    monkeypatch.setattr(base.DeadEndMemory, "knows", counted)
    lifo = queue == "lifo"
    reference = heap_exploration(rt, dj.hadd_value, "sum", False)
    for finish in (dj.hadd_value, dj.relaxed_plan):
        monkeypatch.setattr(base, "DEAD_END_MEMORY", 0)
        plain = dj.sum_exploration(rt, finish, lifo=lifo)
        for size in (1, 32):
            monkeypatch.setattr(base, "DEAD_END_MEMORY", size)
            fast = dj.sum_exploration(rt, finish, lifo=lifo)
            for s in states + states:
                got = fast(s)
                assert got == plain(s), s
                if finish is dj.hadd_value:
                    assert got == reference(s), s
    assert any(calls)


@pytest.mark.parametrize("seed", range(30))
@pytest.mark.parametrize("scale", ["times300", "random"])
def test_specialised_heap_loops_equal_the_shared_one(seed, scale):
    """Costs above BUCKET_MAX_COST (the heap path): the sum and max loops give
    the shared exploration's values and best-supporter relaxed plans."""
    import random

    from ocplan.search.heuristics import dijkstra as dj
    from ocplan.search.heuristics.relaxed_task import RelaxedTask
    from search_dijkstra_reference import heap_exploration

    task = random_task(seed, n_facts=9, n_ops=22, costs=True, zero_costs=True)
    rng = random.Random(seed)
    big = (0, 101, 150, 300, 2000)
    task = task.replace(operators=tuple(
        o.replace(cost=o.cost * 300 if scale == "times300" else rng.choice(big))
        for o in task.operators))
    rt = RelaxedTask(task)
    assert max(rt.costs) > dj.BUCKET_MAX_COST and not dj.small_costs(rt)
    pairs = [(dj.heap_max_exploration(rt, dj.hmax_value),
              heap_exploration(rt, dj.hmax_value, "max", supporters=False))]
    for finish in (dj.hadd_value, dj.relaxed_plan, dj.hadd_and_plan):
        for supporters in (False, True) if finish is dj.hadd_value else (True,):
            pairs.append((dj.sum_exploration(rt, finish, supporters),
                          heap_exploration(rt, finish, "sum", supporters)))

    def norm(r):
        return (r[0], sorted(r[1])) if isinstance(r, tuple) else r

    for s in reachable_states(task):
        for fast, shared in pairs:
            assert norm(fast(s)) == norm(shared(s)), s
    assert HAddHeuristic(task)(task.init) == norm(pairs[1][1](task.init))
    assert norm(HFFHeuristic(task).plan_function(task.init)) == norm(pairs[3][1](task.init))
    assert HMaxHeuristic(task)(task.init) == pairs[0][1](task.init)


@pytest.mark.parametrize("seed", range(20))
def test_pending_list_layers_equal_the_compiled_steps_and_the_operator_masks(seed):
    from ocplan.search.heuristics.layers import (layer_builder, operator_mask_layers_function,
                                                 relaxed_layers_function)
    from ocplan.search.heuristics.relaxed_task import RelaxedTask

    task = random_task(seed, n_facts=9, n_ops=25)
    rt = RelaxedTask(task)
    pending = relaxed_layers_function(task, rt)
    compiled = layer_builder(task, rt, compile_after=0)
    masks = operator_mask_layers_function(task, rt)
    gm = task.goal_mask
    unreachable = 0
    for s in range(1 << 9):
        if (s & gm) != gm:
            expected = pending(s)
            assert masks(s) == expected  # both up to the goals or to the fixpoint
            if (expected[-1] & gm) != gm:
                unreachable += 1
                assert expected[-1] == (expected[-1] | _closure(task, s))  # a fixpoint
                expected = None
            assert compiled(s) == expected
    assert unreachable < (1 << 9)  # some states reach the goals


def _closure(task, s):
    """The relaxed closure of s, operator by operator (no layers)."""
    while True:
        n = s
        for pm, am in zip(task.pre_mask, task.add_mask):
            if (s & pm) == pm:
                n |= am
        if n == s:
            return s
        s = n


# Seeds whose 12-operator random tasks have both relaxed dead ends and states
# that reach the goals.
@pytest.mark.parametrize("seed", [1, 4, 6, 7, 8, 9, 10, 13, 17, 19])
def test_remembered_dead_ends_are_exactly_the_relaxed_dead_ends(seed):
    """The dead-end memory answers None exactly for the states whose relaxed
    closure lacks a goal, in any order of states and with any memory size, and
    it does answer some of them without layering."""
    import random

    from ocplan.search.heuristics.layers import relaxed_layers_function, remember_dead_ends
    from ocplan.search.heuristics.relaxed_task import RelaxedTask

    task = random_task(seed, n_facts=9, n_ops=12)
    rt = RelaxedTask(task)
    gm = task.goal_mask
    states = [s for s in range(1 << 9) if (s & gm) != gm]
    random.Random(seed).shuffle(states)
    dead = {s for s in states if (_closure(task, s) & gm) != gm}
    assert dead and len(dead) < len(states)
    for size in (1, 4, 32):
        calls = []
        pending = relaxed_layers_function(task, rt)

        def counted(s, pending=pending, calls=calls):
            calls.append(s)
            return pending(s)

        layered = remember_dead_ends(counted, gm, size)
        for s in states + states:
            out = layered(s)
            assert (out is None) == (s in dead), s
            if out is not None:
                assert out == pending(s)
        assert len(calls) < 2 * len(states)  # remembered, not layered again


@pytest.mark.parametrize("seed", range(5))
def test_timed_layer_builder_gives_the_same_layers_in_every_mode(seed, monkeypatch):
    """The builder switches between pending lists and the compiled tree by
    measured speed; whichever it picks, the layers are the pending lists' ones."""
    from ocplan.search.heuristics import layers
    from ocplan.search.heuristics.layers import layer_builder, relaxed_layers_function
    from ocplan.search.heuristics.relaxed_task import RelaxedTask

    task = random_task(seed, n_facts=9, n_ops=25)
    rt = RelaxedTask(task)
    pending = relaxed_layers_function(task, rt)
    gm = task.goal_mask
    states = [s for s in range(1 << 9) if (s & gm) != gm]
    for estimate in (0.0, 1e-3, 1.0):  # compile at once, after a while, never
        monkeypatch.setattr(layers, "TREE_BUILD_SECONDS_PER_LITERAL", estimate)
        timed = layer_builder(task, rt)
        for s in states + states:
            expected = pending(s)
            assert timed(s) == (expected if (expected[-1] & gm) == gm else None)


@pytest.mark.parametrize("seed", range(10))
def test_ff_difficulty_grouped_and_flat_achiever_scans_choose_the_same(seed, monkeypatch):
    """Achievers grouped by a key precondition are a speed-up only: every state
    gets the same relaxed plan as with the plain scan in rank order."""
    from ocplan.search.heuristics import hff

    task = random_task(seed, n_facts=9, n_ops=40, neg=False)
    gm = task.goal_mask
    monkeypatch.setattr(hff, "GROUP_ACHIEVERS_OVER", 1 << 30)
    flat = HFFHeuristic(task, "difficulty").plan_function
    monkeypatch.setattr(hff, "GROUP_ACHIEVERS_OVER", 0)
    monkeypatch.setattr(hff, "GROUP_SIZE_AT_LEAST", 1)
    grouped = HFFHeuristic(task, "difficulty").plan_function
    for s in range(1 << 9):
        if (s & gm) != gm:
            assert grouped(s) == flat(s)


@pytest.mark.parametrize("seed", range(10))
def test_ff_difficulty_one_precondition_achievers_by_mask_choose_the_same(seed, monkeypatch):
    """The mask test for one-precondition achievers is a speed-up only: the same
    relaxed plans as testing each achiever in rank order."""
    from ocplan.search.heuristics import hff

    base = random_task(seed, n_facts=9, n_ops=60, neg=False)
    # Without precondition-free operators (which turn the mask test off).
    task = base.replace(operators=tuple(op for op in base.operators if op.pre))
    gm = task.goal_mask
    monkeypatch.setattr(hff, "SINGLES_AT_LEAST", 1 << 30)
    each = HFFHeuristic(task, "difficulty").plan_function
    monkeypatch.setattr(hff, "SINGLES_AT_LEAST", 1)
    by_mask = HFFHeuristic(task, "difficulty").plan_function
    checked = 0
    for s in range(1 << 9):
        if (s & gm) != gm:
            assert by_mask(s) == each(s)
            checked += by_mask(s)[0] > 1
    assert checked > 50  # states with real relaxed plans, not only dead ends
