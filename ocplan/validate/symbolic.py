"""Symbolic plan validation with VAL's semantics, on the PDDL AST.

Each step's schema is instantiated here, directly with the step's arguments, and
applied to a set of ground atoms.  Nothing from ``ocplan.task`` or
``ocplan.search`` is used, so a bug in instantiation cannot hide behind the
validator.

Per step: the action exists, the arity matches, every argument is a declared
object or constant of a compatible type, the precondition holds (negative
literals and equality included; for ADL any formula: ``or``, ``imply``,
``exists``, ``forall``, ``not`` over a formula); then the effects are collected
in the state before the step -- the unconditional ones and, for every
conditional effect and every binding of its ``forall`` variables over their
types, those whose condition holds -- and all deletes are applied, then all adds
(so an atom both deleted and added stays true).  A step's cost is its constant
or the value of its cost term in the problem's init.  After the last step the
goal is checked.  The first failure is reported with every unsatisfied literal,
VAL-style, and every false compound condition ground as the domain writes it
(for a ``forall``, the failing instances with their binding).

Quantifiers range over every object and constant whose type is the variable's
type or a subtype (an empty type: ``forall`` true, ``exists`` false).  Derived
predicates (``:derived``) are computed for every state by a naive least
fixpoint over the ground instances of the rules, stratum by stratum (a
predicate used under negation is complete before the rules that negate it); a
domain whose rules cannot be stratified is refused.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Iterator, Sequence

from ocplan.errors import PDDLSemanticError
from ocplan.pddl.ast import (
    And, Atom, Condition, Domain, Exists, ForAll, Imply, Negation, Not, Or, Problem, Schema, Variable,
    is_conjunction, literals,
)
from ocplan.validate.result import GroundAtom, Reason, SymbolicResult, UnsatisfiedCondition, atom_text

_MISSING = object()
Test = Callable[[dict, Any], bool]   # (binding, state) -> truth


@dataclass(frozen=True)
class _Step:
    action: str
    args: tuple[str, ...]
    text: str
    line: int | None


def _as_step(step: Any) -> _Step:
    """Accept a plans.PlanEntry, a search PlanStep, or a (name, arg, ...) tuple."""
    if hasattr(step, "action") and hasattr(step, "args"):
        action = str(step.action).lower()
        args = tuple(str(a).lower() for a in step.args)
        text = getattr(step, "text", None) or "(" + " ".join((action, *args)) + ")"
        return _Step(action, args, text, getattr(step, "line", None))
    seq = [str(x).lower() for x in step]
    return _Step(seq[0], tuple(seq[1:]), "(" + " ".join(seq) + ")", None)


class SymbolicValidator:
    """Holds a domain and problem and checks plans against them (reusable)."""

    def __init__(self, domain: Domain, problem: Problem):
        self.domain = domain
        self.problem = problem
        self.supertypes = domain.supertypes()
        self.object_types: dict[str, tuple[str, ...]] = {}
        for p in (*domain.constants, *problem.objects):
            self.object_types.setdefault(p.name, p.types)
        self.schemas: dict[str, Schema] = {s.name: s for s in domain.schemas}
        # as in Fast Downward and VAL: action costs count under a total-cost metric,
        # otherwise the value of a plan is its length
        self.counts_costs = domain.uses_costs and problem.metric is not None
        self.init: frozenset[GroundAtom] = frozenset(
            (a.predicate, *(str(t.name) for t in a.args)) for a in problem.init if a.predicate != "="
        )
        self.function_values: dict[GroundAtom, int] = {
            (fv.term.predicate, *(str(t.name) for t in fv.term.args)): fv.value for fv in problem.functions
        }
        self._objects: dict[tuple[str, ...], tuple[str, ...]] = {}
        self._tests: dict[int, tuple[Condition, Test]] = {}      # id(condition) -> (condition, its test)
        self._conjunctive: dict[str, bool] = {s.name: is_conjunction(s.pre) for s in domain.schemas}
        self.derived: frozenset[str] = frozenset(ax.predicate for ax in domain.axioms)
        self._strata = self._stratify() if domain.axioms else []

    # -- helpers -----------------------------------------------------------------

    def ancestors(self, types: Iterable[str]) -> set[str]:
        """The given types and all their supertypes."""
        out: set[str] = set()
        for t in types:
            out.update(self.supertypes.get(t, (t, "object")))
        return out

    def object_type_closure(self) -> dict[str, set[str]]:
        """Each object and constant -> its types and their supertypes."""
        return {o: self.ancestors(t) for o, t in self.object_types.items()}

    def type_ok(self, obj: str, required: tuple[str, ...]) -> bool:
        return bool(self.ancestors(self.object_types[obj]) & set(required))

    def objects_of(self, types: tuple[str, ...]) -> tuple[str, ...]:
        """Every object and constant of one of ``types`` or a subtype (constants first)."""
        out = self._objects.get(types)
        if out is None:
            want = set(types)
            out = tuple(o for o, t in self.object_types.items() if self.ancestors(t) & want)
            self._objects[types] = out
        return out

    @staticmethod
    def _ground(atom: Atom, binding: dict[str, str]) -> GroundAtom:
        args = []
        for t in atom.args:
            if isinstance(t, Variable):
                args.append(binding[t.name])
            else:
                args.append(t.name)
        return (atom.predicate, *args)

    @staticmethod
    def holds(atom: GroundAtom, state: frozenset[GroundAtom] | set[GroundAtom]) -> bool:
        if atom[0] == "=":
            return atom[1] == atom[2]
        return atom in state

    def unsatisfied(self, cond: Condition, binding: dict[str, str], state) -> list[tuple[GroundAtom, bool]]:
        """The literals of ``cond`` that are false in ``state``, with their required truth value.
        Only for a conjunction of literals; see ``explain`` for any condition."""
        out = []
        for lit in literals(cond):
            if isinstance(lit, Not):
                atom = self._ground(lit.atom, binding)
                if self.holds(atom, state):
                    out.append((atom, False))
            else:
                atom = self._ground(lit, binding)
                if not self.holds(atom, state):
                    out.append((atom, True))
        return out

    # -- formulas ----------------------------------------------------------------

    def test(self, cond: Condition) -> Test:
        """``cond`` as a function (binding, state) -> bool; ``state`` holds the
        derived atoms too.  The binding is changed while a quantifier runs and
        restored after it."""
        hit = self._tests.get(id(cond))
        if hit is not None and hit[0] is cond:
            return hit[1]
        f = self._build(cond)
        self._tests[id(cond)] = (cond, f)
        return f

    def _build(self, cond: Condition) -> Test:
        if isinstance(cond, Atom):
            return _atom_test(cond)
        if isinstance(cond, (Not, Negation)):
            inner = self.test(cond.atom if isinstance(cond, Not) else cond.body)
            return lambda b, s: not inner(b, s)
        if isinstance(cond, And):
            parts = tuple(self.test(p) for p in cond.parts)
            if len(parts) == 1:
                return parts[0]

            def conj(b, s):
                for p in parts:
                    if not p(b, s):
                        return False
                return True
            return conj
        if isinstance(cond, Or):
            parts = tuple(self.test(p) for p in cond.parts)

            def disj(b, s):
                for p in parts:
                    if p(b, s):
                        return True
                return False
            return disj
        if isinstance(cond, Imply):
            ante, cons = self.test(cond.antecedent), self.test(cond.consequent)
            return lambda b, s: not ante(b, s) or cons(b, s)
        if isinstance(cond, (Exists, ForAll)):
            return self._quantifier(cond)
        raise TypeError(f"not a condition: {cond!r}")

    def _quantifier(self, cond: Exists | ForAll) -> Test:
        body = self.test(cond.body)
        names = tuple(p.name for p in cond.params)
        domains = tuple(self.objects_of(p.types) for p in cond.params)
        exists = isinstance(cond, Exists)
        if len(names) == 1:
            name, objs = names[0], domains[0]

            def one(b, s):
                old = b.get(name, _MISSING)
                try:
                    if exists:
                        for o in objs:
                            b[name] = o
                            if body(b, s):
                                return True
                        return False
                    for o in objs:
                        b[name] = o
                        if not body(b, s):
                            return False
                    return True
                finally:
                    if old is _MISSING:
                        b.pop(name, None)
                    else:
                        b[name] = old
            return one

        def many(b, s):
            olds = [b.get(n, _MISSING) for n in names]
            try:
                for combo in itertools.product(*domains):
                    b.update(zip(names, combo))
                    if bool(body(b, s)) is exists:
                        return exists
                return not exists
            finally:
                for n, old in zip(names, olds):
                    if old is _MISSING:
                        b.pop(n, None)
                    else:
                        b[n] = old
        return many

    def explain(self, cond: Condition, binding: dict[str, str], state,
                quantified: tuple[tuple[str, str], ...] = ()) -> list:
        """What makes ``cond`` false: a list, in source order, of ``(atom, truth)``
        for false literals and ``UnsatisfiedCondition`` for false compound
        conditions; a ``forall`` contributes its failing instances."""
        out: list = []
        self._explain(cond, dict(binding), state, quantified, out)
        return out

    def _explain(self, cond, b, state, quantified, out) -> None:
        if isinstance(cond, Atom):
            if not self.test(cond)(b, state):
                out.append((self._ground(cond, b), True))
        elif isinstance(cond, Not):
            if self.test(cond.atom)(b, state):
                out.append((self._ground(cond.atom, b), False))
        elif isinstance(cond, And):
            for part in cond.parts:
                self._explain(part, b, state, quantified, out)
        elif isinstance(cond, ForAll):
            body = self.test(cond.body)
            names = [p.name for p in cond.params]
            for combo in itertools.product(*(self.objects_of(p.types) for p in cond.params)):
                inner = {**b, **dict(zip(names, combo))}
                if not body(inner, state):
                    self._explain(cond.body, inner, state, (*quantified, *zip(names, combo)), out)
        elif not self.test(cond)(b, state):
            out.append(UnsatisfiedCondition(ground_text(cond, b), quantified))

    # -- derived predicates ------------------------------------------------------

    def _stratify(self) -> list[list[_Rule]]:
        """The rules grouped by stratum, lowest first (each rule split into its disjuncts)."""
        derived = self.derived
        edges: list[tuple[str, str, bool]] = []       # (used, defined, under negation)
        for ax in self.domain.axioms:
            for pred, negative in _uses(ax.body, False):
                if pred in derived:
                    edges.append((pred, ax.predicate, negative))
        level = {p: 0 for p in derived}
        for _ in range(len(derived) + 1):
            changed = False
            for used, defined, negative in edges:
                need = level[used] + (1 if negative else 0)
                if level[defined] < need:
                    level[defined] = need
                    changed = True
            if not changed:
                break
        if changed or any(v > len(derived) for v in level.values()):
            cyclic = sorted(p for p, v in level.items() if v >= len(derived))
            raise PDDLSemanticError(
                f"the derived predicates of domain {self.domain.name!r} cannot be stratified: "
                f"{', '.join(cyclic) or 'a rule'} depends on its own negation", source=self.domain.name)
        strata: list[list[_Rule]] = [[] for _ in range(max(level.values(), default=0) + 1)]
        fresh = itertools.count()
        for ax in self.domain.axioms:
            here = frozenset(p for p, v in level.items() if v == level[ax.predicate])
            head = [p.name for p in ax.params]
            for parts, new in _disjuncts(ax.body, fresh):
                variables = {p.name: p.types for p in ax.params}
                variables.update(new)
                strata[level[ax.predicate]].append(_Rule(self, ax.predicate, head, variables, parts, here))
        return [s for s in strata if s]

    def with_derived(self, state: set[GroundAtom] | frozenset[GroundAtom]) -> set[GroundAtom] | frozenset[GroundAtom]:
        """``state`` and every derived atom that holds in it (``state`` itself without rules)."""
        if not self._strata:
            return state
        view = set(state)
        index = _Index(view)
        for stratum in self._strata:
            changed = True
            while changed:
                changed = False
                for rule in stratum:
                    if rule.run(view, index):
                        changed = True
        return view

    # -- the check ---------------------------------------------------------------

    def validate(self, plan: Sequence[Any], declared_cost: float | None = None) -> SymbolicResult:
        state = set(self.init)
        view = self.with_derived(state)
        cost = 0.0
        for index, raw in enumerate(plan, start=1):
            step = _as_step(raw)
            failure = self._check_step(index, step, view)
            schema = self.schemas.get(step.action)
            if failure is None:
                binding = {p.name: a for p, a in zip(schema.params, step.args)}
                step_cost = self._step_cost(schema, binding)
                if isinstance(step_cost, str):
                    failure = Reason.UNDEFINED_VALUE, f"step {index} {step.text}: {step_cost}", []
            if failure is not None:
                reason, message, unsat = failure
                return SymbolicResult(
                    valid=False, steps_checked=index - 1, cost=cost, reason=reason,
                    failed_step=index, action=step.text, line=step.line, message=message,
                    unsatisfied=tuple(u for u in unsat if isinstance(u, tuple)),
                    conditions=tuple(u for u in unsat if isinstance(u, UnsatisfiedCondition)),
                    final_state=frozenset(state),
                )
            self._apply(schema, binding, state, view)
            view = self.with_derived(state)
            cost += step_cost if self.counts_costs else 1
        goal = self.problem.goal
        if is_conjunction(goal):
            goal_ok, goal_unsat = None, self.unsatisfied(goal, {}, view)
        else:
            goal_ok = self.test(goal)({}, view)
            goal_unsat = [] if goal_ok else self.explain(goal, {}, view)
        warnings = []
        n = len(plan)
        if declared_cost is not None and abs(declared_cost - cost) > 1e-9:
            warnings.append(f"the plan file says cost = {declared_cost:g}, the actions cost {cost:g}")
        if goal_unsat or goal_ok is False:
            return SymbolicResult(
                valid=False, steps_checked=n, cost=cost, reason=Reason.GOAL_NOT_REACHED,
                message=f"the goal is not satisfied after {n} steps: {_listed(goal_unsat)}",
                unsatisfied=tuple(u for u in goal_unsat if isinstance(u, tuple)),
                conditions=tuple(u for u in goal_unsat if isinstance(u, UnsatisfiedCondition)),
                final_state=frozenset(state), warnings=tuple(warnings),
            )
        return SymbolicResult(valid=True, steps_checked=n, cost=cost, final_state=frozenset(state),
                              message="plan valid", warnings=tuple(warnings))

    def _step_cost(self, schema: Schema, binding: dict[str, str]) -> float | str:
        """The cost of the step, or why it has none."""
        if schema.cost_function is None:
            return schema.cost
        term = self._ground(schema.cost_function, binding)
        value = self.function_values.get(term)
        if value is None:
            return (f"its cost {atom_text(term)} has no value in the init of problem "
                    f"{self.problem.name!r}")
        return value

    def _apply(self, schema: Schema, binding: dict[str, str], state: set, view) -> None:
        """Apply the step to ``state``: every effect is decided in ``view`` (the state
        before the step, derived atoms included), then all deletes, then all adds."""
        deletes = [self._ground(a, binding) for a in schema.delete]
        adds = [self._ground(a, binding) for a in schema.add]
        for eff in schema.effects:
            cond = self.test(eff.condition)
            if not eff.params:
                combos: Iterable[tuple[str, ...]] = ((),)
            else:
                combos = itertools.product(*(self.objects_of(p.types) for p in eff.params))
            names = [p.name for p in eff.params]
            for combo in combos:
                b = {**binding, **dict(zip(names, combo))} if names else binding
                if cond(b, view):
                    deletes.extend(self._ground(a, b) for a in eff.delete)
                    adds.extend(self._ground(a, b) for a in eff.add)
        state.difference_update(deletes)
        state.update(adds)

    def _check_step(self, index: int, step: _Step, state) -> tuple[Reason, str, list] | None:
        schema = self.schemas.get(step.action)
        if schema is None:
            known = ", ".join(sorted(self.schemas)) or "none"
            return Reason.UNKNOWN_ACTION, (
                f"step {index} {step.text}: unknown action {step.action!r} "
                f"(the domain {self.domain.name!r} has: {known})"), []
        if len(step.args) != len(schema.params):
            return Reason.WRONG_ARITY, (
                f"step {index} {step.text}: action {schema.name!r} takes {len(schema.params)} "
                f"arguments, the step gives {len(step.args)}"), []
        for pos, (param, arg) in enumerate(zip(schema.params, step.args), start=1):
            if arg not in self.object_types:
                return Reason.UNKNOWN_OBJECT, (
                    f"step {index} {step.text}: unknown object {arg!r} (argument {pos}, ?{param.name}); "
                    f"it is neither an object of problem {self.problem.name!r} nor a constant of the domain"), []
            if not self.type_ok(arg, param.types):
                have = "|".join(self.object_types[arg])
                want = "|".join(param.types)
                return Reason.WRONG_TYPE, (
                    f"step {index} {step.text}: argument {pos} {arg!r} is of type {have}, "
                    f"?{param.name} of {schema.name!r} needs {want}"), []
        binding = {p.name: a for p, a in zip(schema.params, step.args)}
        if self._conjunctive[schema.name]:
            unsat = self.unsatisfied(schema.pre, binding, state)
        else:
            unsat = [] if self.test(schema.pre)(dict(binding), state) else self.explain(schema.pre, binding, state)
        if unsat:
            return Reason.INAPPLICABLE, (
                f"step {index} {step.text}: unsatisfied precondition: {_listed(unsat)}"), unsat
        return None

    def states(self, plan: Sequence[Any]) -> list[frozenset[GroundAtom]]:
        """The states before step 1, after step 1, ... as far as the plan applies
        (basic atoms only, no derived ones)."""
        state = set(self.init)
        view = self.with_derived(state)
        out = [frozenset(state)]
        for index, raw in enumerate(plan, start=1):
            step = _as_step(raw)
            if self._check_step(index, step, view) is not None:
                break
            schema = self.schemas[step.action]
            binding = {p.name: a for p, a in zip(schema.params, step.args)}
            self._apply(schema, binding, state, view)
            view = self.with_derived(state)
            out.append(frozenset(state))
        return out


def _listed(items) -> str:
    return ", ".join(str(u) if isinstance(u, UnsatisfiedCondition)
                     else (atom_text(u[0]) if u[1] else f"(not {atom_text(u[0])})") for u in items)


def _atom_test(atom: Atom) -> Test:
    pred = atom.predicate
    spec = tuple((isinstance(t, Variable), t.name) for t in atom.args)
    if pred == "=":
        (va, a), (vb, b) = spec
        if va and vb:
            return lambda bd, s: bd[a] == bd[b]
        if va:
            return lambda bd, s: bd[a] == b
        if vb:
            return lambda bd, s: a == bd[b]
        return lambda bd, s: a == b
    if not any(v for v, _ in spec):
        ground = (pred, *(n for _, n in spec))
        return lambda bd, s: ground in s
    if len(spec) == 1:
        name = spec[0][1]
        return lambda bd, s: (pred, bd[name]) in s
    if len(spec) == 2:
        (va, a), (vb, b) = spec
        if va and vb:
            return lambda bd, s: (pred, bd[a], bd[b]) in s
    return lambda bd, s: (pred, *[bd[n] if v else n for v, n in spec]) in s


def _uses(cond: Condition, negative: bool):
    """(predicate, under negation) for every atom of ``cond``."""
    if isinstance(cond, Atom):
        yield cond.predicate, negative
    elif isinstance(cond, Not):
        yield cond.atom.predicate, not negative
    elif isinstance(cond, Negation):
        yield from _uses(cond.body, not negative)
    elif isinstance(cond, (And, Or)):
        for p in cond.parts:
            yield from _uses(p, negative)
    elif isinstance(cond, Imply):
        yield from _uses(cond.antecedent, not negative)
        yield from _uses(cond.consequent, negative)
    elif isinstance(cond, (Exists, ForAll)):
        yield from _uses(cond.body, negative)


def ground_text(cond: Condition, binding: dict[str, str]) -> str:
    """``cond`` written as in PDDL, its free variables replaced by their values."""
    if isinstance(cond, Atom):
        args = [binding.get(t.name, str(t)) if isinstance(t, Variable) else t.name for t in cond.args]
        return "(" + " ".join([cond.predicate, *args]) + ")"
    if isinstance(cond, Not):
        return f"(not {ground_text(cond.atom, binding)})"
    if isinstance(cond, Negation):
        return f"(not {ground_text(cond.body, binding)})"
    if isinstance(cond, (And, Or)):
        word = "and" if isinstance(cond, And) else "or"
        return "(" + " ".join([word, *(ground_text(p, binding) for p in cond.parts)]) + ")"
    if isinstance(cond, Imply):
        return f"(imply {ground_text(cond.antecedent, binding)} {ground_text(cond.consequent, binding)})"
    if isinstance(cond, (Exists, ForAll)):
        word = "exists" if isinstance(cond, Exists) else "forall"
        inner = {k: v for k, v in binding.items() if k not in {p.name for p in cond.params}}
        typed = " ".join(f"?{p.name} - {p.types[0]}" if len(p.types) == 1
                         else f"?{p.name} - (either {' '.join(p.types)})" for p in cond.params)
        return f"({word} ({typed}) {ground_text(cond.body, inner)})"
    return str(cond)


# -- rules of derived predicates as join plans ------------------------------------
#
# A rule body is split into disjuncts (``or`` distributed, ``exists`` in a
# positive position pulled out with fresh variable names); each disjunct is then
# a conjunction evaluated as a nested loop: positive atoms are matched against
# the atoms of the state (binding their variables), ``(= ?v c)`` binds ``?v``,
# a variable no atom binds runs over its type, and every other part is a test
# placed as soon as its variables are bound.  The union over the disjuncts is
# exactly the body; without ``or``/``exists`` this is the naive check with the
# bindings that cannot succeed skipped.

_MAX_DISJUNCTS = 64


def _rename(cond: Condition, names: dict[str, str]) -> Condition:
    """``cond`` with its free variables renamed by ``names``."""
    if not names:
        return cond
    if isinstance(cond, Atom):
        return Atom(cond.predicate, tuple(Variable(names.get(t.name, t.name)) if isinstance(t, Variable) else t
                                          for t in cond.args))
    if isinstance(cond, Not):
        return Not(_rename(cond.atom, names))
    if isinstance(cond, Negation):
        return Negation(_rename(cond.body, names))
    if isinstance(cond, And):
        return And(tuple(_rename(p, names) for p in cond.parts))
    if isinstance(cond, Or):
        return Or(tuple(_rename(p, names) for p in cond.parts))
    if isinstance(cond, Imply):
        return Imply(_rename(cond.antecedent, names), _rename(cond.consequent, names))
    if isinstance(cond, (Exists, ForAll)):
        inner = {k: v for k, v in names.items() if k not in {p.name for p in cond.params}}
        return type(cond)(cond.params, _rename(cond.body, inner))
    return cond


def _free(cond: Condition) -> set[str]:
    if isinstance(cond, Atom):
        return {t.name for t in cond.args if isinstance(t, Variable)}
    if isinstance(cond, Not):
        return _free(cond.atom)
    if isinstance(cond, Negation):
        return _free(cond.body)
    if isinstance(cond, (And, Or)):
        return set().union(*map(_free, cond.parts)) if cond.parts else set()
    if isinstance(cond, Imply):
        return _free(cond.antecedent) | _free(cond.consequent)
    if isinstance(cond, (Exists, ForAll)):
        return _free(cond.body) - {p.name for p in cond.params}
    return set()


def _disjuncts(cond: Condition, fresh: Iterator[int]):
    """``cond`` as a list of (parts, new variables) whose union is ``cond``; the
    new variables (name, types) are those of pulled-out ``exists``."""
    if isinstance(cond, Or):
        out = []
        for p in cond.parts:
            out.extend(_disjuncts(p, fresh))
            if len(out) > _MAX_DISJUNCTS:
                return [([cond], [])]
        return out
    if isinstance(cond, And):
        out = [([], [])]
        for p in cond.parts:
            sub = _disjuncts(p, fresh)
            out = [(a + b, va + vb) for a, va in out for b, vb in sub]
            if len(out) > _MAX_DISJUNCTS:
                return [([cond], [])]
        return out
    if isinstance(cond, Exists):
        names = {p.name: f"{p.name}#{next(fresh)}" for p in cond.params}
        new = [(names[p.name], p.types) for p in cond.params]
        return [(parts, new + vs) for parts, vs in _disjuncts(_rename(cond.body, names), fresh)]
    return [([cond], [])]


class _Index:
    """The atoms of a state by predicate, and by the values at chosen positions
    (built when a rule first asks for them, kept up to date as atoms are derived)."""

    def __init__(self, atoms: Iterable[GroundAtom]):
        self.by_pred: dict[str, list[GroundAtom]] = {}
        for atom in atoms:
            self.by_pred.setdefault(atom[0], []).append(atom)
        self.keyed: dict[tuple[str, tuple[int, ...]], dict[tuple[str, ...], list[GroundAtom]]] = {}
        self.keys_of: dict[str, list[tuple[tuple[int, ...], dict]]] = {}

    def lookup(self, pred: str, positions: tuple[int, ...], values: tuple[str, ...]) -> list[GroundAtom]:
        if not positions:
            return self.by_pred.get(pred, [])
        table = self.keyed.get((pred, positions))
        if table is None:
            table = {}
            for atom in self.by_pred.get(pred, ()):
                table.setdefault(tuple(atom[i] for i in positions), []).append(atom)
            self.keyed[(pred, positions)] = table
            self.keys_of.setdefault(pred, []).append((positions, table))
        return table.get(values, [])

    def add(self, atom: GroundAtom) -> None:
        self.by_pred.setdefault(atom[0], []).append(atom)
        for positions, table in self.keys_of.get(atom[0], ()):
            table.setdefault(tuple(atom[i] for i in positions), []).append(atom)


class _Rule:
    """One disjunct of one rule, as a list of steps run by ``derive``."""

    def __init__(self, validator: "SymbolicValidator", predicate: str, head: list[str],
                 variables: dict[str, tuple[str, ...]], parts: list[Condition], derived_here: frozenset[str]):
        self.predicate = predicate
        self.head = tuple(head)
        objs = {v: frozenset(validator.objects_of(t)) for v, t in variables.items()}
        atoms = [p for p in parts if isinstance(p, Atom) and p.predicate != "="]
        binders = [p for p in parts if isinstance(p, Atom) and p.predicate == "="]
        tests = [p for p in parts if not (isinstance(p, Atom))]
        bound: set[str] = set()
        steps: list[tuple] = []
        checked_head = False
        while True:
            for t in list(tests):
                if _free(t) <= bound:
                    steps.append(("test", validator.test(t)))
                    tests.remove(t)
            for t in list(binders):
                free = _free(t)
                if free <= bound:
                    steps.append(("test", validator.test(t)))
                    binders.remove(t)
            if not checked_head and set(self.head) <= bound:
                steps.append(("known",))
                checked_head = True
            if bound >= set(variables) and not atoms and not binders and not tests:
                break
            eq = next((t for t in binders if len(_free(t) - bound) == 1), None)
            if eq is not None:
                binders.remove(eq)
                (ka, a), (kb, b) = ((isinstance(x, Variable), x.name) for x in eq.args)
                if ka and kb and a == b:
                    continue
                new, other = (a, (kb, b)) if ka and a not in bound else (b, (ka, a))
                steps.append(("eq", new, other[0], other[1], objs[new]))
                bound.add(new)
                continue
            if atoms:
                def score(a):
                    args = [t for t in a.args]
                    known = sum(1 for t in args if not isinstance(t, Variable) or t.name in bound)
                    return (known == len(args), known, a.predicate not in derived_here, -len(args))
                best = max(atoms, key=score)
                atoms.remove(best)
                spec = []
                seen: set[str] = set()
                for t in best.args:
                    if not isinstance(t, Variable):
                        spec.append((0, t.name, None))
                    elif t.name in bound or t.name in seen:
                        spec.append((1, t.name, None))
                    else:
                        spec.append((2, t.name, objs[t.name]))
                        seen.add(t.name)
                if all(k != 2 for k, _, _ in spec):
                    steps.append(("test", validator.test(best)))
                else:
                    keyed = tuple(pos for pos, (k, _, _) in enumerate(spec, start=1) if k != 2)
                    steps.append(("match", best.predicate, tuple(spec), keyed,
                                  tuple((k, name) for k, name, _ in spec if k != 2)))
                    bound |= seen
                continue
            rest = [v for v in variables if v not in bound]
            if not rest:   # only tests left whose variables are all bound: placed above
                break
            v = rest[0]
            steps.append(("enum", v, tuple(sorted(objs[v]))))
            bound.add(v)
        self.steps = tuple(steps)

    def run(self, view: set, index: _Index) -> bool:
        """Add every head atom the disjunct gives in ``view`` (and ``index``); any new?"""
        steps, n, pred, head = self.steps, len(self.steps), self.predicate, self.head
        found = []

        def go(i: int, b: dict) -> None:
            while i < n:
                step = steps[i]
                kind = step[0]
                if kind == "test":
                    if not step[1](b, view):
                        return
                elif kind == "known":
                    if (pred, *(b[v] for v in head)) in view:
                        return
                elif kind == "eq":
                    _, new, is_var, other, allowed = step
                    val = b[other] if is_var else other
                    if val not in allowed:
                        return
                    b[new] = val
                elif kind == "enum":
                    _, v, objs = step
                    for o in objs:
                        b[v] = o
                        go(i + 1, b)
                    b.pop(v, None)
                    return
                else:   # match
                    _, p, spec, keyed, key = step
                    values = tuple(b[name] if k == 1 else name for k, name in key)
                    for atom in index.lookup(p, keyed, values):
                        ok = True
                        newly = []
                        for pos, (k, name, allowed) in enumerate(spec, start=1):
                            val = atom[pos]
                            if k == 0:
                                if val != name:
                                    ok = False
                                    break
                            elif k == 1:
                                if b[name] != val:
                                    ok = False
                                    break
                            elif val in allowed:
                                b[name] = val
                                newly.append(name)
                            else:
                                ok = False
                                break
                        if ok:
                            go(i + 1, b)
                        for name in newly:
                            del b[name]
                    return
                i += 1
            atom = (pred, *(b[v] for v in head))
            if atom not in view:
                view.add(atom)
                index.add(atom)
                found.append(atom)

        go(0, {})
        return bool(found)

def validate_symbolic(domain: Domain, problem: Problem, plan: Sequence[Any],
                      declared_cost: float | None = None) -> SymbolicResult:
    """Check ``plan`` (PlanEntry, PlanStep or tuples) against ``domain`` and ``problem``."""
    return SymbolicValidator(domain, problem).validate(plan, declared_cost)
