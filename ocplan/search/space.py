"""The state registry (no node objects) and plan extraction.

A state id is an index into parallel lists: ``states[i]`` (the bitmask),
``g[i]``, ``parent[i]`` (-1 at the root) and ``via[i]`` (the operator that led
there, -1 at the root).  ``index`` maps a state back to its id.  Searches bind
these lists to local names and append to them directly in their loops.

Open lists pack a state id into the low ``SID_BITS`` bits of an int key
(``h << SID_BITS | id``, ...), so the heap compares plain ints, not tuples.
"""
from __future__ import annotations

from ocplan.search.result import Plan, PlanStep
from ocplan.task.strips import GroundTask

#: Bits of a state id in an open-list key: 2**40 states is far beyond what a
#: pure-Python search can store, and h or g values above them stay exact.
SID_BITS = 40
SID_MASK = (1 << SID_BITS) - 1


class StateRegistry:
    __slots__ = ("index", "states", "g", "parent", "via")

    def __init__(self, init: int) -> None:
        self.index: dict[int, int] = {init: 0}
        self.states: list[int] = [init]
        self.g: list[int] = [0]
        self.parent: list[int] = [-1]
        self.via: list[int] = [-1]

    def __len__(self) -> int:
        return len(self.states)

    def tables(self) -> tuple:
        """(index, states, g, parent, via, index.get): what a search loop binds
        to local names."""
        return self.index, self.states, self.g, self.parent, self.via, self.index.get

    def add(self, state: int, g: int, parent: int, via: int) -> int:
        """Register a new state; returns its id (the caller checks it is new)."""
        sid = len(self.states)
        self.index[state] = sid
        self.states.append(state)
        self.g.append(g)
        self.parent.append(parent)
        self.via.append(via)
        return sid

    def operator_path(self, sid: int) -> list[int]:
        """Operator ids from the root to state ``sid``."""
        ops = []
        parent, via = self.parent, self.via
        while parent[sid] >= 0:
            ops.append(via[sid])
            sid = parent[sid]
        ops.reverse()
        return ops


def loop_tables(task: GroundTask) -> tuple:
    """What a search loop binds to local names, once per search: per operator
    the mask that keeps the facts it does not delete and its add mask, the
    task's ``finish_step`` (None for STRIPS), the costs, and the goal masks.
    ``keep, step, adds, cost, gm, gn = loop_tables(task)``."""
    return ([~d for d in task.del_mask], task.finish_step, task.add_mask, task.cost,
            task.goal_mask, task.goal_neg_mask)


def make_plan(task: GroundTask, op_ids: list[int]) -> Plan:
    """The lifted plan of a sequence of operator ids; cost = sum of their costs."""
    ops = task.operators
    steps = tuple(PlanStep(ops[o].name, ops[o].args) for o in op_ids)
    return Plan(steps=steps, cost=sum(ops[o].cost for o in op_ids))


def check_plan(task: GroundTask, op_ids: list[int]) -> bool:
    """Replay ground operators from the initial state: all applicable, goal reached."""
    s = task.init
    for o in op_ids:
        if not task.applicable(s, o):
            return False
        s = task.apply(s, o)
    return task.is_goal(s)
