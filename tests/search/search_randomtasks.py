"""Small random STRIPS tasks for parity and optimality tests (seeded, deterministic)."""
from __future__ import annotations

import random

from ocplan.task.strips import GroundTask, Operator


def random_task(seed: int, n_facts: int = 8, n_ops: int = 14, neg: bool = True,
                costs: bool = False, zero_costs: bool = False) -> GroundTask:
    rng = random.Random(seed)
    facts = tuple(("p", str(i)) for i in range(n_facts))
    ops = []
    for i in range(n_ops):
        pre = sorted(rng.sample(range(n_facts), rng.randint(0, 3)))
        free = [f for f in range(n_facts) if f not in pre]
        pre_neg = sorted(rng.sample(free, rng.randint(0, 1))) if neg and free else []
        add = sorted(rng.sample(range(n_facts), rng.randint(1, 2)))
        dele = sorted(f for f in rng.sample(range(n_facts), rng.randint(0, 2)) if f not in add)
        if costs:
            cost = rng.randint(0 if zero_costs else 1, 5)
        else:
            cost = 1
        ops.append(Operator(f"op{i}", (str(i % 3),), tuple(pre), tuple(pre_neg),
                            tuple(add), tuple(dele), cost))
    init = 0
    for f in rng.sample(range(n_facts), rng.randint(1, 3)):
        init |= 1 << f
    goal = tuple(sorted(rng.sample(range(n_facts), rng.randint(1, 3))))
    free = [f for f in range(n_facts) if f not in goal]
    goal_neg = tuple(sorted(rng.sample(free, 1))) if neg and free and rng.random() < 0.3 else ()
    return GroundTask(facts=facts, operators=tuple(ops), init=init, goal=goal,
                      goal_neg=goal_neg, unit_cost=not costs, name=f"random{seed}")


def big_random_task(seed: int, n_facts: int, n_ops: int, max_pre: int = 6) -> GroundTask:
    """A larger task for timing the successor generator (not a test oracle)."""
    rng = random.Random(seed)
    facts = tuple(("p", str(i)) for i in range(n_facts))
    ops = []
    for i in range(n_ops):
        pre = tuple(sorted(rng.sample(range(n_facts), rng.randint(1, max_pre))))
        add = tuple(sorted(rng.sample(range(n_facts), 2)))
        dele = tuple(f for f in pre[:2] if f not in add)
        ops.append(Operator(f"op{i}", (), pre, (), add, dele, 1))
    init = 0
    for f in rng.sample(range(n_facts), n_facts // 4):
        init |= 1 << f
    return GroundTask(facts=facts, operators=tuple(ops), init=init, goal=(0,), name="big")
