"""What every heuristic declares, and the state decoder relaxations share.

A heuristic is built once per task.  Searches call ``heuristic.function``
(a bare function ``state -> int | math.inf``, bound to a local name in the hot
loop); heuristics with preferred operators also offer
``heuristic.preferred_function``: ``state -> (h, preferred operator ids)``.
"""
from __future__ import annotations

import math
from collections.abc import Callable

from ocplan.task.strips import GroundTask, Operator

INF = math.inf
AXIOM_OPERATOR = "ocplan:axiom"  # name of the relaxed operators made from axioms


class Heuristic:
    """Base class: subclasses set the class attributes and ``self.function``."""

    name: str = ""
    admissible: bool = False            # never overestimates the optimal cost
    consistent: bool = False            # h(s) <= c(o) + h(o(s))
    preferred_operators: bool = False   # offers preferred_function
    # h = inf only for true dead ends: pruning such states loses no solution.
    safe_dead_ends: bool = True
    supports_negative_conditions: bool = True  # sound (if weaker) with pre_neg/goal_neg

    function: Callable[[int], float]
    preferred_function: Callable[[int], tuple[float, list[int]]] | None = None

    def __init__(self, task: GroundTask) -> None:
        self.task = task

    def __call__(self, state: int) -> float:
        return self.function(state)

    def __repr__(self) -> str:
        return f"<heuristic {self.name}>"


# Relaxed dead ends whose fixpoints a relaxation remembers (0: none).
DEAD_END_MEMORY = 32


class DeadEndMemory:
    """The relaxed fixpoints of the last ``size`` relaxed dead ends (default
    ``DEAD_END_MEMORY``), for the layers (``heuristics.layers``) and the
    Dijkstra explorations (``heuristics.dijkstra``).

    A fixpoint F of a dead end lacks a goal and is closed under the relaxed
    operators, so every state s within it (``s & ~F == 0``) has its relaxed
    closure within F: a dead end too, known for one big-int test instead of an
    exploration to the fixpoint.  A search's dead ends come from a few regions
    (floortile p01: 32 fixpoints answer 84 % of its 234,000 dead ends at about
    20 tests per state), so they are tried most recently used first."""

    def __init__(self, size: int | None = None) -> None:
        self.size = DEAD_END_MEMORY if size is None else size
        self.outside: list[int] = []  # ~F per fixpoint, most recently used first

    def knows(self, state: int) -> bool:
        """Whether ``state`` lies within a remembered fixpoint."""
        outside = self.outside
        for i, out in enumerate(outside):
            if not state & out:
                if i:
                    outside.insert(0, outside.pop(i))
                return True
        return False

    def remember(self, fixpoint: int) -> None:
        if self.size:
            self.outside.insert(0, ~fixpoint)
            if len(self.outside) > self.size:
                self.outside.pop()


def relaxed_view(task: GroundTask) -> tuple[GroundTask, list[int] | None]:
    """The delete relaxation's view of an ADL task as a STRIPS task, and per
    view operator the task operator it belongs to (-1: an axiom); for a STRIPS
    task, the task itself and None.

    As in Fast Downward, every conditional effect is an operator of its own
    (the operator's preconditions and the effect's, the operator's cost) and
    every axiom an operator of cost 0 (body -> head).  Operator ``i`` of the
    task stays operator ``i`` of the view (its unconditional effects), so
    preferred operators need no renumbering but for the extra ones."""
    if not task.is_adl:
        return task, None
    cached = task.__dict__.get("_relaxed_view")
    if cached is not None:
        return cached
    ops = [o.replace(effects=()) for o in task.operators]
    owner = list(range(len(ops)))
    for i, op in enumerate(task.operators):
        for e in op.effects:
            ops.append(Operator(op.name, op.args, tuple(sorted({*op.pre, *e.pre})), (), e.add, (),
                                op.cost))
            owner.append(i)
    for ax in task.axioms:
        ops.append(Operator(AXIOM_OPERATOR, (), ax.body, (), (ax.head,), (), 0))
        owner.append(-1)
    view = GroundTask(task.facts, tuple(ops), task.init, task.goal, task.goal_neg,
                      unit_cost=task.unit_cost and not task.axioms, name=task.name)
    task.__dict__["_relaxed_view"] = (view, owner)
    return view, owner


def preferred_in_task(preferred_function, owner: list[int] | None):
    """``preferred_function`` of a view (``relaxed_view``) answering with the
    task's operators: effect operators map to theirs, axioms are dropped."""
    if owner is None or preferred_function is None:
        return preferred_function

    def preferred(state, inner=preferred_function, owner=owner):
        h, ops = inner(state)
        return h, list(dict.fromkeys(owner[o] for o in ops if owner[o] >= 0))

    return preferred


# Decoding a bitmask state into its fact ids.  Per byte position a table maps the
# byte's value to the fact ids it holds: one C-level list extension per
# non-zero byte, about half the time of a bit-twiddling loop.
_TABLE_LIMIT_BYTES = 256  # up to 2048 facts: tables of 256 x 256 tuples at most

_BYTE_BITS = tuple(tuple(k for k in range(8) if b >> k & 1) for b in range(256))


_decoders: dict[int, Callable[[int], list[int]]] = {}


def make_decoder(n_facts: int) -> Callable[[int], list[int]]:
    """A function ``state -> sorted list of the fact ids set in state``.  One per
    fact count is kept: its tables take milliseconds to build, and the heuristic, the successor generator and the plan
    post-processing of a task all need one."""
    decode = _decoders.get(n_facts)
    if decode is None:
        if len(_decoders) >= 8:  # a bounded cache: tables of big tasks weigh megabytes
            _decoders.clear()
        decode = _decoders[n_facts] = _build_decoder(n_facts)
    return decode


def _build_decoder(n_facts: int) -> Callable[[int], list[int]]:
    nbytes = max(1, (n_facts + 7) // 8)
    if nbytes <= _TABLE_LIMIT_BYTES:
        tables = tuple(tuple([tuple([o + k for k in bb]) for bb in _BYTE_BITS])
                       for o in range(0, 8 * nbytes, 8))

        def decode(state: int, tables=tables, nbytes=nbytes, zip=zip) -> list[int]:
            out: list[int] = []
            for table, byte in zip(tables, state.to_bytes(nbytes, "little")):
                if byte:
                    out += table[byte]
            return out

        return decode

    byte_bits = _BYTE_BITS

    def decode_large(state: int, byte_bits=byte_bits, nbytes=nbytes) -> list[int]:
        out: list[int] = []
        base = -8
        for byte in state.to_bytes(nbytes, "little"):
            base += 8
            if byte:
                for k in byte_bits[byte]:
                    out.append(base + k)
        return out

    return decode_large
