"""Axiom evaluation (ocplan.task.axioms) against a naive fix point."""
import random

import pytest

from ocplan.task import axioms as ax_module
from ocplan.task.strips import Axiom


def naive(rules, derived, state):
    s = {f for f in range(64) if state >> f & 1} - set(derived)
    for level in sorted({r.stratum for r in rules}):
        changed = True
        while changed:
            changed = False
            for r in rules:
                if r.stratum == level and r.head not in s and set(r.body) <= s \
                        and not set(r.body_neg) & s:
                    s.add(r.head)
                    changed = True
    return sum(1 << f for f in s)


def random_rules(rng):
    fluents = list(range(10))
    derived = list(range(10, 22))
    level = {d: rng.randrange(3) for d in derived}
    rules = []
    for _ in range(rng.randrange(1, 30)):
        head = rng.choice(derived)
        pos = rng.sample(fluents + [d for d in derived if level[d] <= level[head]],
                         rng.randrange(0, 3))
        neg = rng.sample(fluents + [d for d in derived if level[d] < level[head]],
                         rng.randrange(0, 2))
        rules.append(Axiom(head, tuple(sorted(pos)), tuple(sorted(set(neg) - set(pos))),
                           level[head]))
    return rules, tuple(derived)


@pytest.mark.parametrize("compiled", [True, False])
def test_derive_equals_a_naive_fix_point(compiled, monkeypatch):
    if not compiled:
        monkeypatch.setattr(ax_module, "MAX_COMPILED_RULES", 0)
    rng = random.Random(3)
    for _ in range(300):
        rules, derived = random_rules(rng)
        derive = ax_module.derive_function(rules, derived)
        for _ in range(5):
            state = rng.getrandbits(22)
            assert derive(state) == naive(rules, derived, state)


def test_recursive_rules_reach_the_fix_point():
    # reach(x) <- start(x); reach(y) <- reach(x), edge(x, y): a chain 0 -> 1 -> ... -> 5
    edges = [(i, i + 1) for i in range(5)]
    reach = {i: 10 + i for i in range(6)}
    rules = [Axiom(reach[0], (0,), ())] + [Axiom(reach[b], (reach[a],), ()) for a, b in edges]
    rules.reverse()  # an order in which one pass would not do
    derive = ax_module.derive_function(rules, tuple(reach.values()))
    assert derive(1) == 1 | sum(1 << reach[i] for i in range(6))
