"""A brute-force reference for ADL semantics, written for the tests.

It shares nothing with ``ocplan.task`` (nor with the validator): formulas are
evaluated directly on sets of ground atoms, every action is tried with every
binding of its parameters, derived predicates are computed by a naive
stratified fix point.  Slow on purpose; only for small problems.
"""
from __future__ import annotations

from collections import deque
from itertools import product

from ocplan.pddl import ast


class Reference:
    def __init__(self, domain: ast.Domain, problem: ast.Problem):
        self.domain, self.problem = domain, problem
        sup = domain.supertypes()
        self.objects: dict[str, set] = {}
        for o in (*domain.constants, *problem.objects):
            for t in o.types:
                for s in sup.get(t, (t, "object")):
                    self.objects.setdefault(s, set()).add(o.name)
        self.objects.setdefault("object", set())
        self.values = {(v.term.predicate, *(a.name for a in v.term.args)): v.value
                       for v in problem.functions}
        self.costs = domain.uses_costs and problem.metric is not None
        self.derived = {a.predicate for a in domain.axioms}
        self.strata = self._strata()

    # --- formulas ----------------------------------------------------------------

    def of_types(self, types) -> list[str]:
        out: set = set()
        for t in types:
            out |= self.objects.get(t, set())
        return sorted(out)

    def term(self, t, b):
        return b[t.name] if isinstance(t, ast.Variable) else t.name

    def holds(self, c, s, b) -> bool:
        if isinstance(c, ast.Atom):
            args = tuple(self.term(t, b) for t in c.args)
            if c.predicate == "=":
                return args[0] == args[1]
            return (c.predicate, *args) in s
        if isinstance(c, ast.Not):
            return not self.holds(c.atom, s, b)
        if isinstance(c, ast.Negation):
            return not self.holds(c.body, s, b)
        if isinstance(c, ast.And):
            return all(self.holds(p, s, b) for p in c.parts)
        if isinstance(c, ast.Or):
            return any(self.holds(p, s, b) for p in c.parts)
        if isinstance(c, ast.Imply):
            return not self.holds(c.antecedent, s, b) or self.holds(c.consequent, s, b)
        test = all if isinstance(c, ast.ForAll) else any
        return test(self.holds(c.body, s, {**b, **dict(zip([p.name for p in c.params], vals))})
                    for vals in product(*(self.of_types(p.types) for p in c.params)))

    # --- derived predicates ----------------------------------------------------

    def _strata(self) -> list[list[ast.Axiom]]:
        level = {p: 0 for p in self.derived}
        for _ in range(len(level) + 1):
            for ax in self.domain.axioms:
                for atom, neg in _atoms(ax.body, False):
                    if atom.predicate in level:
                        level[ax.predicate] = max(level[ax.predicate],
                                                  level[atom.predicate] + (1 if neg else 0))
        out: dict[int, list] = {}
        for ax in self.domain.axioms:
            out.setdefault(level[ax.predicate], []).append(ax)
        return [out[k] for k in sorted(out)]

    def derive(self, state: frozenset) -> frozenset:
        s = {a for a in state if a[0] not in self.derived}
        for axioms in self.strata:
            changed = True
            while changed:
                changed = False
                for ax in axioms:
                    names = [p.name for p in ax.params]
                    for vals in product(*(self.of_types(p.types) for p in ax.params)):
                        atom = (ax.predicate, *vals)
                        if atom not in s and self.holds(ax.body, s, dict(zip(names, vals))):
                            s.add(atom)
                            changed = True
        return frozenset(s)

    # --- transitions -----------------------------------------------------------

    def successors(self, s: frozenset):
        for schema in self.domain.schemas:
            names = [p.name for p in schema.params]
            for vals in product(*(self.of_types(p.types) for p in schema.params)):
                b = dict(zip(names, vals))
                if not self.holds(schema.pre, s, b):
                    continue
                add = {self.ground(a, b) for a in schema.add}
                dele = {self.ground(a, b) for a in schema.delete}
                for e in schema.effects:
                    enames = [p.name for p in e.params]
                    for evals in product(*(self.of_types(p.types) for p in e.params)):
                        eb = {**b, **dict(zip(enames, evals))}
                        if self.holds(e.condition, s, eb):
                            add |= {self.ground(a, eb) for a in e.add}
                            dele |= {self.ground(a, eb) for a in e.delete}
                t = self.derive(frozenset((s - dele) | add))
                yield (schema.name, *vals), t, self.cost(schema, b)

    def ground(self, atom, b):
        return (atom.predicate, *(self.term(t, b) for t in atom.args))

    def cost(self, schema, b) -> int:
        if not self.costs:
            return 1
        if schema.cost_function is None:
            return schema.cost
        return self.values[self.ground(schema.cost_function, b)]

    def initial(self) -> frozenset:
        return self.derive(frozenset((a.predicate, *(t.name for t in a.args))
                                     for a in self.problem.init))

    def is_goal(self, s) -> bool:
        return self.holds(self.problem.goal, s, {})

    def optimal_cost(self, max_states: int = 200_000) -> int | None:
        """Uniform-cost search: the optimal plan cost, None if unsolvable."""
        import heapq

        start = self.initial()
        best = {start: 0}
        heap = [(0, 0, start)]
        counter = 1
        while heap:
            g, _, s = heapq.heappop(heap)
            if g > best[s]:
                continue
            if self.is_goal(s):
                return g
            for _, t, c in self.successors(s):
                if g + c < best.get(t, float("inf")):
                    best[t] = g + c
                    heapq.heappush(heap, (g + c, counter, t))
                    counter += 1
            if len(best) > max_states:
                raise RuntimeError("state space too large for the reference")
        return None

    def run(self, steps) -> tuple[bool, int]:
        """Replay ``steps`` ((name, arg, ...) tuples): (valid and reaches the goal, cost)."""
        s = self.initial()
        cost = 0
        for step in steps:
            for label, t, c in self.successors(s):
                if label == tuple(step):
                    s, cost = t, cost + c
                    break
            else:
                return False, cost
        return self.is_goal(s), cost


def _atoms(c, neg):
    if isinstance(c, ast.Atom):
        yield c, neg
    elif isinstance(c, ast.Not):
        yield c.atom, not neg
    elif isinstance(c, ast.Negation):
        yield from _atoms(c.body, not neg)
    elif isinstance(c, ast.Imply):
        yield from _atoms(c.antecedent, not neg)
        yield from _atoms(c.consequent, neg)
    elif isinstance(c, (ast.And, ast.Or)):
        for p in c.parts:
            yield from _atoms(p, neg)
    else:
        yield from _atoms(c.body, neg)
