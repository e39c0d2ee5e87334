"""The ground task: facts and operators as integers, states as bitmasks.

A state is a Python ``int`` whose bit ``i`` is set when fact ``i`` holds.  The
search reads the per-operator masks (``pre_mask`` ...) as plain lists; the
tuples of fact ids are kept for heuristics, which walk facts one by one.

ADL tasks carry two more things (both empty for STRIPS, whose hot path is
untouched):

* conditional effects (``Operator.effects``): each fires when its condition
  holds in the state *before* the step; all deletes of a step are applied
  before all its adds;
* axioms (``GroundTask.axioms``): rules ``head <- body, not body_neg`` for
  the derived facts, in strata.  Derived facts are part of every state the
  search sees: ``finish_step`` and ``init`` have them evaluated, so
  preconditions and goals read them like any other fact.
"""
from __future__ import annotations

TYPE_CHECKING = False
if TYPE_CHECKING:  # typing costs 4.5 ms at start-up; annotations only need it for checkers
    from typing import Any

from ocplan.records import FrozenError, Record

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


class CondEffect(Record):
    """A ground conditional effect: if ``pre`` hold and ``pre_neg`` do not
    (in the state before the step), ``add`` and ``delete`` apply."""

    pre: tuple[int, ...]
    pre_neg: tuple[int, ...]
    add: tuple[int, ...]
    delete: tuple[int, ...]


class Operator(Record):
    """A ground action.  ``name``/``args`` are the lifted step it came from;
    ``add``/``delete`` are unconditional, ``effects`` conditional."""

    name: str
    args: tuple[str, ...]
    pre: tuple[int, ...]
    pre_neg: tuple[int, ...]
    add: tuple[int, ...]
    delete: tuple[int, ...]
    cost: int = 1
    effects: tuple[CondEffect, ...] = ()

    def __str__(self) -> str:
        return "(" + " ".join((self.name, *self.args)) + ")"


class Axiom(Record):
    """A ground rule for a derived fact: ``head`` holds if every fact of
    ``body`` does and none of ``body_neg``.  Strata are evaluated in order, each
    to a fix point; a negated derived fact belongs to an earlier stratum."""

    head: int
    body: tuple[int, ...]
    body_neg: tuple[int, ...]
    stratum: int = 0

    def __str__(self) -> str:
        return "(" + " ".join((self.name, *self.args)) + ")"


class GroundTask:
    """A STRIPS task with deterministic fact and operator ids.

    Immutable.  Written by hand rather than as a record: it derives the masks
    the hot loop reads, and caches per-task tables in its ``__dict__``.
    ``==`` compares the fields up to ``derived`` (not ``stats``, the symmetry
    or the masks)."""

    facts: tuple[GroundAtom, ...]          # fact id = position
    operators: tuple[Operator, ...]        # operator id = position
    init: State
    goal: tuple[int, ...]                  # facts that must hold
    goal_neg: tuple[int, ...]              # facts that must not hold
    unit_cost: bool                        # True when every cost is 1 (no :action-costs)
    name: str
    # Set by ocplan.task.instantiate: an InstantiationStats (counts and time).
    stats: object
    # Derived once; the hot loop reads these lists.
    pre_mask: list[int]
    neg_mask: list[int]
    add_mask: list[int]
    del_mask: list[int]
    cost: list[int]
    goal_mask: int
    goal_neg_mask: int

    axioms: tuple[Axiom, ...]             # rules of the derived facts (ADL), else ()
    derived: tuple[int, ...]               # the derived facts, ascending
    # None for STRIPS: then a step is (state & ~del_mask[o]) | add_mask[o].
    # Else finish_step(state, o, strips_successor) -> the real successor.
    finish_step: object
    # Optional, set by ocplan.search.symmetry.symmetric_instantiate (for
    # --optimal) through ``with_symmetry``: a TaskSymmetry (per group element,
    # a permutation of the fact ids and of the operator ids), None when there is
    # none or it was not looked for; ``symmetry_info`` its statistics (a dict),
    # None when not looked for.  Orbit A* runs when ``symmetry`` is set.
    symmetry: object
    symmetry_info: dict | None

    _FIELDS = ("facts", "operators", "init", "goal", "goal_neg", "unit_cost", "name", "axioms",
               "derived", "stats")
    _COMPARED = _FIELDS[:-1]

    def __init__(self, facts: tuple[GroundAtom, ...], operators: tuple[Operator, ...],
                 init: State, goal: tuple[int, ...], goal_neg: tuple[int, ...] = (),
                 unit_cost: bool = True, name: str = "", axioms: tuple[Axiom, ...] = (),
                 derived: tuple[int, ...] = (), stats: object = None,
                 symmetry: object = None, symmetry_info: dict | None = None) -> None:
        set_ = object.__setattr__
        set_(self, "axioms", axioms)
        set_(self, "derived", derived)
        set_(self, "facts", facts)
        set_(self, "operators", operators)
        set_(self, "init", init)
        set_(self, "goal", goal)
        set_(self, "goal_neg", goal_neg)
        set_(self, "unit_cost", unit_cost)
        set_(self, "name", name)
        set_(self, "stats", stats)
        self.__dict__.update(symmetry=symmetry, symmetry_info=symmetry_info)
        ops = operators
        set_(self, "pre_mask", [mask(o.pre) for o in ops])
        set_(self, "neg_mask", [mask(o.pre_neg) for o in ops])
        set_(self, "add_mask", [mask(o.add) for o in ops])
        set_(self, "del_mask", [mask(o.delete) for o in ops])
        set_(self, "cost", [o.cost for o in ops])
        set_(self, "goal_mask", mask(goal))
        set_(self, "goal_neg_mask", mask(goal_neg))
        adl = axioms or any(o.effects for o in ops)
        set_(self, "finish_step", _adl_step_function(self) if adl else None)
        if axioms:  # the initial state holds its derived facts too
            set_(self, "init", self.derive(init))

    def __setattr__(self, name: str, value: Any) -> None:
        raise FrozenError(f"cannot assign to field {name!r} of a GroundTask")

    def __delattr__(self, name: str) -> None:
        raise FrozenError(f"cannot delete field {name!r} of a GroundTask")

    def _key(self) -> tuple:
        return tuple(getattr(self, f) for f in self._COMPARED)

    def __eq__(self, other: object) -> bool:
        if other.__class__ is self.__class__:
            return self._key() == other._key()
        return NotImplemented

    def __hash__(self) -> int:
        return hash(self._key())

    def __repr__(self) -> str:
        parts = ", ".join(f"{f}={getattr(self, f)!r}" for f in self._COMPARED)
        return f"GroundTask({parts})"

    def replace(self, **changes: Any) -> GroundTask:
        """A new task with some fields changed (masks derived again).  The
        symmetry is dropped unless given (``symmetry=``, ``symmetry_info=``): it
        permutes fact and operator ids, which changed fields may renumber."""
        for f in self._FIELDS:
            changes.setdefault(f, getattr(self, f))
        return GroundTask(**changes)

    def with_symmetry(self, symmetry: object, info: dict) -> GroundTask:
        """This task carrying ``symmetry`` and its ``symmetry_info``; everything
        else is shared (the masks are not derived again)."""
        task = object.__new__(GroundTask)
        task.__dict__.update(self.__dict__, symmetry=symmetry, symmetry_info=info)
        return task

    @property
    def n_facts(self) -> int:
        return len(self.facts)

    @property
    def is_adl(self) -> bool:
        """Conditional effects or axioms: searches call ``finish_step``."""
        return self.finish_step is not None

    def derive(self, state: State) -> State:
        """``state`` with its derived facts recomputed from the axioms."""
        return _derive_function(self)(state) if self.axioms else state

    def key_preconditions(self) -> list[int]:
        """Per operator, its positive precondition needed by the fewest
        operators (ties: the lower fact id), or -1 without preconditions: as
        a rule a rarely true fact, under which the operator indexes of the
        successor generator and the relaxation file it.  Computed once."""
        keys = self.__dict__.get("_key_preconditions")
        if keys is None:
            needed = [0] * len(self.facts)
            for op in self.operators:
                for f in op.pre:
                    needed[f] += 1
            keys = [min(op.pre, key=lambda f: (needed[f], f)) if op.pre else -1
                    for op in self.operators]
            self.__dict__["_key_preconditions"] = keys
        return keys

    def is_goal(self, state: State) -> bool:
        return (state & self.goal_mask) == self.goal_mask and not (state & self.goal_neg_mask)

    def applicable(self, state: State, op: int) -> bool:
        pm = self.pre_mask[op]
        return (state & pm) == pm and not (state & self.neg_mask[op])

    def apply(self, state: State, op: int) -> State:
        t = (state & ~self.del_mask[op]) | self.add_mask[op]
        return t if self.finish_step is None else self.finish_step(state, op, t)

    def atoms(self, state: State) -> list[GroundAtom]:
        return [self.facts[i] for i in bits(state)]


def _derive_function(task: GroundTask):
    """The task's compiled axiom evaluation (``ocplan.task.axioms``), made once."""
    fn = task.__dict__.get("_derive")
    if fn is None:
        from ocplan.task.axioms import derive_function

        fn = task.__dict__["_derive"] = derive_function(task.axioms, task.derived)
    return fn


def _adl_step_function(task: GroundTask):
    """``finish_step(state, op, t)``: ``t`` is the STRIPS successor (the
    unconditional effects); add the conditional effects that fire in
    ``state`` (deletes of every effect before adds) and derive."""
    effects = [[(mask(e.pre), mask(e.pre_neg), mask(e.add), mask(e.delete)) for e in o.effects]
               or None for o in task.operators]
    dels, adds = task.del_mask, task.add_mask
    derive = _derive_function(task) if task.axioms else None

    def finish_step(state: State, op: int, t: State, effects=effects, dels=dels, adds=adds,
                    derive=derive) -> State:
        conditional = effects[op]
        if conditional is not None:
            a = adds[op]
            d = dels[op]
            for pre, neg, add, delete in conditional:
                if (state & pre) == pre and not state & neg:
                    a |= add
                    d |= delete
            t = (state & ~d) | a
        return t if derive is None else derive(t)

    return finish_step
