import random

import pytest

from ocplan.search.decision_tree import MAX_DEPTH
from ocplan.search.successors import NaiveSuccessors, SuccessorGenerator, indexed_applicable
from ocplan.task.strips import GroundTask, Operator

from search_randomtasks import big_random_task, random_task
from search_reference import reachable_states


@pytest.mark.parametrize("seed", range(40))
def test_parity_on_reachable_states(seed):
    task = random_task(seed, n_facts=9, n_ops=25)
    fast, naive = SuccessorGenerator(task, compile_after=0), NaiveSuccessors(task)
    for s in reachable_states(task):
        assert fast(s) == naive(s)


@pytest.mark.parametrize("seed", range(5))
def test_parity_on_random_states_of_a_larger_task(seed):
    task = big_random_task(seed, n_facts=120, n_ops=600)
    fast, naive = SuccessorGenerator(task, compile_after=0), NaiveSuccessors(task)
    rng = random.Random(seed)
    for _ in range(200):
        s = rng.getrandbits(120) & rng.getrandbits(120) | rng.getrandbits(120) & rng.getrandbits(120)
        got = fast(s)
        assert got == naive(s)
        assert len(got) == len(set(got))


def test_every_state_of_a_small_task_with_negative_preconditions():
    task = random_task(7, n_facts=6, n_ops=30, neg=True)
    fast, naive = SuccessorGenerator(task, compile_after=0), NaiveSuccessors(task)
    for s in range(1 << 6):
        assert fast(s) == naive(s)


def test_operators_deeper_than_the_tree_cap_are_checked_by_masks():
    n = MAX_DEPTH + 10
    facts = tuple(("f", str(i)) for i in range(n + 1))
    deep = Operator("deep", (), tuple(range(n)), (n,), (n,), (), 1)
    shallow = Operator("shallow", (), (0,), (), (n,), (), 1)
    task = GroundTask(facts, (deep, shallow), init=0, goal=(n,))
    gen = SuccessorGenerator(task, compile_after=0)
    everything_but_last = (1 << n) - 1
    assert sorted(gen(everything_but_last)) == [0, 1]
    assert gen(everything_but_last | 1 << n) == [1]  # negative precondition of deep fails
    assert gen(everything_but_last & ~(1 << (n - 1))) == [1]  # last positive precondition fails
    assert gen(0) == []


def test_operator_without_preconditions_always_applicable():
    facts = (("a",), ("b",))
    task = GroundTask(facts, (Operator("free", (), (), (), (0,), (), 1),), init=0, goal=(0,))
    gen = SuccessorGenerator(task, compile_after=0)
    assert gen(0) == [0] and gen(3) == [0]


def test_task_without_operators():
    task = GroundTask((("a",),), (), init=0, goal=(0,))
    assert SuccessorGenerator(task, compile_after=0)(0) == []


def test_scans_first_then_switches_to_the_compiled_tree():
    task = random_task(3, n_facts=9, n_ops=25)
    gen, naive = SuccessorGenerator(task, compile_after=5), NaiveSuccessors(task)
    states = reachable_states(task)
    assert len(states) > 10
    for i, s in enumerate(states):
        assert sorted(gen(s)) == naive(s)
        assert gen.compiled == (i >= 4)
    assert gen.source is not None and SuccessorGenerator(task).compiled is False


@pytest.mark.parametrize("seed", range(5))
def test_the_operator_index_equals_the_scan(seed):
    # What the generator answers with before it compiles its tree.
    task = big_random_task(seed, n_facts=120, n_ops=600)
    small = random_task(seed, n_facts=9, n_ops=25)
    rng = random.Random(seed)
    for t, states in ((task, [rng.getrandbits(120) | rng.getrandbits(120) for _ in range(200)]),
                      (small, list(reachable_states(small)))):
        indexed, naive = indexed_applicable(t), NaiveSuccessors(t)
        for s in states:
            assert indexed(s) == naive(s)


@pytest.mark.parametrize("estimate,compiles", [(0.0, True), (1.0, False)])
def test_timed_switch_compiles_once_the_index_has_cost_the_estimate(estimate, compiles,
                                                                   monkeypatch):
    from ocplan.search import successors

    monkeypatch.setattr(successors, "INDEX_SECONDS_PER_LITERAL", estimate)
    task = random_task(4, n_facts=9, n_ops=25)
    gen, naive = SuccessorGenerator(task), NaiveSuccessors(task)
    for s in reachable_states(task):
        assert gen(s) == naive(s)  # the same sorted list before and after the switch
    assert gen.compiled is compiles
