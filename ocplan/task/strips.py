"""The ground STRIPS task: facts and operators as integers, states as bitmasks.

A state is a Python ``int`` whose bit ``i`` is set when fact ``i`` holds.  The
search reads the per-operator masks (``pre_mask`` ...) as plain lists; the
tuples of fact ids are kept for heuristics, which walk facts one by one.
"""
from __future__ import annotations

from dataclasses import dataclass, field

GroundAtom = tuple[str, ...]  # ("on", "a", "b"): predicate first, then objects
State = int


def mask(fact_ids) -> int:
    m = 0
    for f in fact_ids:
        m |= 1 << f
    return m


def bits(state: int) -> list[int]:
    """The ids of the facts set in ``state``, ascending."""
    out = []
    s = state
    while s:
        low = s & -s
        out.append(low.bit_length() - 1)
        s ^= low
    return out


@dataclass(frozen=True, slots=True)
class Operator:
    """A ground action.  ``name``/``args`` are the lifted step it came from."""

    name: str
    args: tuple[str, ...]
    pre: tuple[int, ...]
    pre_neg: tuple[int, ...]
    add: tuple[int, ...]
    delete: tuple[int, ...]
    cost: int = 1

    def __str__(self) -> str:
        return "(" + " ".join((self.name, *self.args)) + ")"


@dataclass(frozen=True)
class GroundTask:
    """A STRIPS task with deterministic fact and operator ids."""

    facts: tuple[GroundAtom, ...]          # fact id = position
    operators: tuple[Operator, ...]        # operator id = position
    init: State
    goal: tuple[int, ...]                  # facts that must hold
    goal_neg: tuple[int, ...] = ()         # facts that must not hold
    unit_cost: bool = True                 # True when every cost is 1 (no :action-costs)
    name: str = ""
    # Set by ocplan.task.instantiate: an InstantiationStats (counts and time).
    stats: object = field(default=None, compare=False, repr=False)
    # Derived once; the hot loop reads these lists.
    pre_mask: list[int] = field(init=False, repr=False, compare=False)
    neg_mask: list[int] = field(init=False, repr=False, compare=False)
    add_mask: list[int] = field(init=False, repr=False, compare=False)
    del_mask: list[int] = field(init=False, repr=False, compare=False)
    cost: list[int] = field(init=False, repr=False, compare=False)
    goal_mask: int = field(init=False, repr=False, compare=False)
    goal_neg_mask: int = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        ops = self.operators
        set_ = object.__setattr__
        set_(self, "pre_mask", [mask(o.pre) for o in ops])
        set_(self, "neg_mask", [mask(o.pre_neg) for o in ops])
        set_(self, "add_mask", [mask(o.add) for o in ops])
        set_(self, "del_mask", [mask(o.delete) for o in ops])
        set_(self, "cost", [o.cost for o in ops])
        set_(self, "goal_mask", mask(self.goal))
        set_(self, "goal_neg_mask", mask(self.goal_neg))

    @property
    def n_facts(self) -> int:
        return len(self.facts)

    def is_goal(self, state: State) -> bool:
        return (state & self.goal_mask) == self.goal_mask and not (state & self.goal_neg_mask)

    def applicable(self, state: State, op: int) -> bool:
        pm = self.pre_mask[op]
        return (state & pm) == pm and not (state & self.neg_mask[op])

    def apply(self, state: State, op: int) -> State:
        return (state & ~self.del_mask[op]) | self.add_mask[op]

    def atoms(self, state: State) -> list[GroundAtom]:
        return [self.facts[i] for i in bits(state)]
