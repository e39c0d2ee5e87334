"""Hand-built GroundTasks with known optimal costs."""
from __future__ import annotations

from ocplan.task.strips import GroundTask, Operator


def op(name, pre=(), add=(), delete=(), cost=1, pre_neg=(), args=()):
    return Operator(name, tuple(args), tuple(pre), tuple(pre_neg), tuple(add), tuple(delete), cost)


def detour_task(unit: bool = False) -> GroundTask:
    """at-A(0) at-B(1) at-C(2) done(3).  Goal: at-C and done; done only at B.
    Optimal: A->B, do, B->C (cost 3); the A->C shortcut costs 3 alone."""
    facts = (("at", "a"), ("at", "b"), ("at", "c"), ("done",))
    ops = (
        op("move", [0], [1], [0], 1, args=("a", "b")),
        op("move", [1], [2], [1], 1, args=("b", "c")),
        op("move", [0], [2], [0], 1 if unit else 3, args=("a", "c")),
        op("work", [1], [3], [], 1, args=("b",)),
    )
    return GroundTask(facts, ops, init=0b0001, goal=(2, 3), unit_cost=unit, name="detour")


def chain_task(n: int = 6, shortcut_cost: int = 10) -> GroundTask:
    """A line 0..n-1, unit steps, plus an expensive one-step shortcut 0 -> n-1.
    Optimal cost n-1; BFS finds the one-step shortcut (not optimal)."""
    facts = tuple(("at", str(i)) for i in range(n))
    ops = [op("step", [i], [i + 1], [i], 1, args=(str(i), str(i + 1))) for i in range(n - 1)]
    ops.append(op("jump", [0], [n - 1], [0], shortcut_cost, args=("0", str(n - 1))))
    return GroundTask(facts, tuple(ops), init=1, goal=(n - 1,), unit_cost=False, name="chain")


def zero_cost_task() -> GroundTask:
    """Free moves and a paid one.  f0 -> f1 (0), f1 -> f2 (0), f0 -> f2 (1), f2 -> goal f3 (2).
    Optimal cost 2 with four facts; plan cost must count zero costs right."""
    facts = tuple(("f", str(i)) for i in range(4))
    ops = (
        op("free1", [0], [1], [0], 0),
        op("free2", [1], [2], [1], 0),
        op("paid", [0], [2], [0], 1),
        op("finish", [2], [3], [], 2),
    )
    return GroundTask(facts, ops, init=1, goal=(3,), unit_cost=False, name="zero")


def door_task() -> GroundTask:
    """Negative preconditions and goals: go through a door only when not locked;
    unlocking needs the key; the goal also requires the alarm to be off.
    facts: locked(0) have-key(1) inside(2) alarm(3).  Optimal: take-key,
    unlock, enter, disarm = 4."""
    facts = (("locked",), ("have-key",), ("inside",), ("alarm",))
    ops = (
        op("take-key", [], [1], [], pre_neg=[1]),
        op("unlock", [0, 1], [], [0]),
        op("enter", [], [2, 3], [], pre_neg=[0, 2]),
        op("disarm", [2, 3], [], [3]),
    )
    return GroundTask(facts, ops, init=0b0001, goal=(2,), goal_neg=(3,), name="door")


def relaxed_solvable_unsolvable_task() -> GroundTask:
    """The goal is reachable in the delete relaxation (which ignores negative
    preconditions) but not really: 'g' needs 'x' false, and 'x' is true and never deleted."""
    facts = (("x",), ("y",), ("g",))
    ops = (
        op("make-y", [0], [1], []),
        op("reach-g", [1], [2], [], pre_neg=[0]),
        op("toggle", [1], [], [1]),
    )
    return GroundTask(facts, ops, init=0b001, goal=(2,), name="trap")


def relaxed_unreachable_task() -> GroundTask:
    facts = (("x",), ("y",), ("g",))
    ops = (op("make-y", [0], [1], [0]), op("undo", [1], [0], [1]))
    return GroundTask(facts, ops, init=0b001, goal=(2,), name="dead")


def grid_task(n: int) -> GroundTask:
    """An n x n grid walk from a corner to the far corner; cost 2(n-1).  Large
    state spaces without a goal (goal_neg of the start) come from big n."""
    facts = tuple(("at", str(x), str(y)) for x in range(n) for y in range(n))
    ops = []
    for x in range(n):
        for y in range(n):
            for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                u, v = x + dx, y + dy
                if 0 <= u < n and 0 <= v < n:
                    ops.append(op("move", [x * n + y], [u * n + v], [x * n + y],
                                  args=(str(x), str(y), str(u), str(v))))
    return GroundTask(facts, tuple(ops), init=1, goal=(n * n - 1,), name=f"grid{n}")


def counter_task(bits: int) -> GroundTask:
    """A binary counter over ``bits`` facts: 2**bits states, goal all bits set.
    Increment operators: set bit i when bits below i are set, clearing them.
    Only one plan of length 2**bits - 1: a big space for limit tests."""
    facts = tuple(("bit", str(i)) for i in range(bits))
    ops = []
    for i in range(bits):
        ops.append(op("inc", list(range(i)), [i], list(range(i)), pre_neg=[i], args=(str(i),)))
    return GroundTask(facts, tuple(ops), init=0, goal=tuple(range(bits)), name=f"counter{bits}")
