"""Test-only helpers that share no code with instantiation: an exhaustive
uniform-cost search over a GroundTask, and a plan checker that works on the
AST directly (substitute, check, delete then add)."""
from __future__ import annotations

import heapq

from ocplan.pddl.ast import Atom, Domain, Not, Problem, Variable, literals
from ocplan.task.strips import GroundTask


def optimal_plan(task: GroundTask, max_states: int = 200_000):
    """(cost, [operator ids]) of a cheapest plan, None if none exists; raises
    if more than ``max_states`` states are reached."""
    start = task.init
    best = {start: 0}
    parent: dict[int, tuple[int, int]] = {}
    heap = [(0, 0, start)]
    tie = 0
    while heap:
        g, _, s = heapq.heappop(heap)
        if g > best[s]:
            continue
        if task.is_goal(s):
            plan = []
            while s != start:
                s, op = parent[s]
                plan.append(op)
            return g, plan[::-1]
        for op in range(len(task.operators)):
            if task.applicable(s, op):
                t = task.apply(s, op)
                ng = g + task.cost[op]
                if ng < best.get(t, ng + 1):
                    best[t] = ng
                    parent[t] = (s, op)
                    tie += 1
                    heapq.heappush(heap, (ng, tie, t))
                    if len(best) > max_states:
                        raise RuntimeError("state space too large for this test")
    return None


def plan_is_valid(domain: Domain, problem: Problem, steps: list[tuple[str, tuple[str, ...]]]) -> bool:
    """Replays ``steps`` ((action, args) pairs) with PDDL semantics."""
    sup = domain.supertypes()
    obj_types: dict[str, set[str]] = {}
    for p in (*domain.constants, *problem.objects):
        for t in p.types:
            obj_types.setdefault(p.name, set()).update(sup.get(t, (t, "object")))
    state = {(a.predicate, *(t.name for t in a.args)) for a in problem.init}
    for name, args in steps:
        schema = domain.schema(name)
        if schema is None or len(args) != len(schema.params):
            return False
        env = {}
        for param, value in zip(schema.params, args):
            if not (obj_types.get(value, set()) & set(param.types)):
                return False
            env[param.name] = value

        def ground(atom: Atom) -> tuple:
            return (atom.predicate, *(env[t.name] if isinstance(t, Variable) else t.name
                                      for t in atom.args))
        if not all(_holds(lit, ground, state) for lit in literals(schema.pre)):
            return False
        state = (state - {ground(a) for a in schema.delete}) | {ground(a) for a in schema.add}
    return all(_holds(lit, lambda a: (a.predicate, *(t.name for t in a.args)), state)
               for lit in literals(problem.goal))


def _holds(lit, ground, state) -> bool:
    negated = isinstance(lit, Not)
    a = ground(lit.atom if negated else lit)
    value = (a[1] == a[2]) if a[0] == "=" else (a in state)
    return value != negated
