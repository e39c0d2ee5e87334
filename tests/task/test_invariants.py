"""Mutex pruning removes only operators that are never applicable."""
from pathlib import Path

import pytest

from ocplan.task.instantiate import instantiate

from task_oc_like import oc_like
from task_randomdomains import random_invariant_task, random_task


def reachable_states(task, limit=100_000):
    seen = {task.init}
    stack = [task.init]
    while stack:
        s = stack.pop()
        for op in range(len(task.operators)):
            if task.applicable(s, op):
                t = task.apply(s, op)
                if t not in seen:
                    seen.add(t)
                    stack.append(t)
                    assert len(seen) <= limit
    return seen


def applicable_somewhere(task):
    """Names of the operators applicable in at least one reachable state."""
    out = set()
    for s in reachable_states(task):
        for op in range(len(task.operators)):
            if task.applicable(s, op):
                out.add(str(task.operators[op]))
    return out


def test_oc_like_prunes_the_face_touching_two_things():
    d, p = oc_like(4)
    full = instantiate(d, p, prune_mutex=False)
    pruned = instantiate(d, p)
    assert len(full.operators) == 27378
    assert len(pruned.operators) == pruned.stats.operators == 18240
    assert pruned.stats.reachable_operators == 18240  # pruned inside the join
    # facts only the pruned operators could reach are gone too
    assert set(pruned.facts) < set(full.facts) and (full.n_facts, pruned.n_facts) == (281, 263)
    kept = {str(o) for o in pruned.operators}
    # ?obj-hand = ?obj-loc needs (oc f b0 air) and (oc f b0 tablel): gone
    assert "(pick bottom b0 tablel bottom top top)" not in kept
    assert "(pick front b0 tablel bottom top top)" in kept


def test_oc_like_two_blocks_nothing_applicable_is_pruned():
    d, p = oc_like(2)
    full = instantiate(d, p, prune_mutex=False)
    pruned = instantiate(d, p)
    assert len(pruned.operators) < len(full.operators)
    needed = applicable_somewhere(full)
    assert needed <= {str(o) for o in pruned.operators}


def check_keeps_applicable(domain, problem):
    full = instantiate(domain, problem, prune_mutex=False)
    pruned = instantiate(domain, problem)
    names = [str(o) for o in pruned.operators]
    assert set(names) <= {str(o) for o in full.operators}
    assert applicable_somewhere(full) <= set(names)
    return len(full.operators) - len(names)


def small(domain, problem) -> bool:
    """Few enough facts for an exhaustive state enumeration."""
    return instantiate(domain, problem, prune_mutex=False).n_facts <= 12


@pytest.mark.parametrize("seed", range(600))
def test_random_invariant_tasks_keep_every_applicable_operator(seed):
    task = random_invariant_task(seed)
    if small(*task):
        check_keeps_applicable(*task)


def test_random_invariant_tasks_do_prune():
    tasks = [random_invariant_task(seed) for seed in range(600)]
    tested = [t for t in tasks if small(*t)]
    assert len(tested) >= 500
    pruned = [t for t in tested if len(instantiate(*t).operators) <
              len(instantiate(*t, prune_mutex=False).operators)]
    assert len(pruned) >= 25


@pytest.mark.parametrize("seed", range(100))
def test_random_tasks_keep_every_applicable_operator(seed):
    domain, problem = random_task(seed)
    if small(domain, problem):
        check_keeps_applicable(domain, problem)


def test_ground_check_rejects_an_unbalanced_operator():
    from ocplan.task.invariants import prune_mutex_operators
    from ocplan.task.strips import Operator

    facts = (("at", "a", "p1"), ("at", "a", "p2"), ("go",))
    both = Operator("both", (), (0, 1), (), (2,), ())
    # 'teleport' adds (at a p2) without requiring and deleting (at a p1):
    # then (at a p1) and (at a p2) can hold together and 'both' is applicable.
    teleport = Operator("teleport", (), (), (), (1,), ())
    kept = prune_mutex_operators(facts, [both, teleport], {0}, [frozenset({("at", (0,))})])
    assert kept == [both, teleport]
    # a proper move frees the old place: 'both' is never applicable
    move = Operator("move", (), (0,), (), (1,), (0,))
    assert prune_mutex_operators(facts, [both, move], {0}, [frozenset({("at", (0,))})]) == [move]
    # an initial state that already breaks the invariant proves nothing
    assert prune_mutex_operators(facts, [both, move], {0, 1}, [frozenset({("at", (0,))})]) == [both, move]
    # adding two atoms with one key breaks it too
    split = Operator("split", (), (0,), (), (1, 3), (0,))
    facts4 = facts + (("at", "a", "p3"),)
    assert prune_mutex_operators(facts4, [both, split], {0}, [frozenset({("at", (0,))})]) == [both, split]


def test_restrict_to_reachable_renumbers_and_keeps_goal_facts():
    from ocplan.task.simplify import restrict_to_reachable
    from ocplan.task.strips import Operator

    facts = (("a",), ("b",), ("c",), ("d",))
    ops = [Operator("ab", (), (0,), (), (1,), (3,)),   # deletes d, never reached
           Operator("cd", (), (2,), (3,), (3,), ()),   # needs c: unreachable
           Operator("ba", (), (1,), (2,), (0,), (1,))]  # c never true: pre_neg dropped
    new_facts, new_ops, new_id = restrict_to_reachable(facts, ops, {0}, {3})
    assert new_facts == (("a",), ("b",), ("d",))
    assert new_id == {0: 0, 1: 1, 3: 2}
    assert [(o.name, o.pre, o.pre_neg, o.add, o.delete) for o in new_ops] == [
        ("ab", (0,), (), (1,), ()), ("ba", (1,), (), (0,), (1,))]
    # nothing to remove: the same facts, no mapping
    same_facts, same_ops, mapping = restrict_to_reachable(
        facts[:2], [Operator("ab", (), (0,), (), (1,), ())], {0}, set())
    assert mapping is None and same_facts == facts[:2] and len(same_ops) == 1


def lifted_vs_ground(domain, problem):
    """(groups proved on the schemas, the ground check's verdict on each)."""
    import ocplan.task.instantiate as inst
    from ocplan.task import invariants as inv

    task = instantiate(domain, problem, prune_mutex=False)
    lifted = []
    typing = inst._TypeTable(domain, inst._objects(domain, problem))
    added = {a.predicate for s in domain.schemas for a in (*s.add, *s.delete)}
    statics = frozenset(a.predicate for a in problem.init if a.predicate not in added)
    for s in domain.schemas:
        a = inst._lift(s, typing, statics)
        if a is not None:
            lifted.append(a)
    init_atoms = {inst._ground(a) for a in problem.init}
    groups = [g for g in inv.lifted_candidates(lifted) if inv.initially_true(g, init_atoms)]
    proven = [g for g in groups if inv.lifted_proof(g, lifted)]
    init_ids = {i for i, f in enumerate(task.facts) if f in init_atoms}
    alive, _ = inv.ground_proof(task.facts, list(task.operators), init_ids, proven)
    return proven, alive


@pytest.mark.parametrize("seed", range(0, 600, 3))
def test_groups_proved_on_schemas_pass_the_ground_check(seed):
    proven, alive = lifted_vs_ground(*random_invariant_task(seed))
    assert all(alive), [sorted(g) for g, ok in zip(proven, alive) if not ok]


def test_untyped_oc_like_is_proved_with_observed_values():
    # With declared types only, (oc f x air) and (oc f x ?loc) may be one atom
    # (?loc = air), so the schema-level proof fails; the values ?loc takes in
    # the relaxed-reachable actions (never air) prove it, and the second join
    # prunes inside the join.
    proven, _ = lifted_vs_ground(*oc_like(2))
    assert not any(("oc", (0, 1)) in g for g in proven)
    task = instantiate(*oc_like(2))
    assert (len(task.operators), task.stats.reachable_operators, task.stats.mutex_operators) == (
        4800, 4800, 0)
    assert len(instantiate(*oc_like(2), prune_mutex=False).operators) == 7650


ROOT = Path(__file__).resolve().parents[2]
IPC = ["blocks", "depot", "driverlog", "grid", "gripper", "logistics00", "miconic", "mprime",
       "rovers", "satellite", "storage", "tpp", "zenotravel", "childsnack-opt14-strips"]


@pytest.mark.parametrize("name", IPC)
def test_ipc_groups_proved_on_schemas_pass_the_ground_check(ipc_dir, name):
    from ocplan.pddl import parse_domain_file, parse_problem_file

    dom = parse_domain_file(ipc_dir / name / "domain.pddl")
    proven, alive = lifted_vs_ground(dom, parse_problem_file(ipc_dir / name / "p02.pddl", dom))
    assert all(alive)


def test_typed_paper_domain_is_proved_on_the_schemas():
    from ocplan.pddl import parse_domain_file, parse_problem_file

    dom = parse_domain_file(ROOT / "domains" / "oc" / "domain.pddl")
    prob = parse_problem_file(ROOT / "domains" / "oc" / "paper-16.pddl", dom)
    proven, alive = lifted_vs_ground(dom, prob)
    assert any(("oc", (0, 1)) in g for g in proven) and all(alive)
    task = instantiate(dom, prob)
    assert task.stats.mutex_operators == 0  # all pruned inside the join
    assert len(task.operators) < len(instantiate(dom, prob, prune_mutex=False).operators)
