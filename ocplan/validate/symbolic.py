"""Symbolic plan validation with VAL's semantics, on the PDDL AST.

Each step's schema is instantiated here, directly with the step's arguments, and
applied to a set of ground atoms.  Nothing from ``ocplan.task`` or
``ocplan.search`` is used, so a bug in instantiation cannot hide behind the
validator.

Per step: the action exists, the arity matches, every argument is a declared
object or constant of a compatible type, every precondition literal holds
(negative literals and equality included); then all deletes are applied, then
all adds (so an atom both deleted and added stays true).  After the last step
the goal is checked.  The first failure is reported with every unsatisfied
literal, VAL-style.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable, Sequence

from ocplan.pddl.ast import Atom, Condition, Domain, Not, Problem, Schema, Variable, literals
from ocplan.validate.result import GroundAtom, Reason, SymbolicResult, atom_text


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
        """The literals of ``cond`` that are false in ``state``, with their required truth value."""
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

    # -- the check ---------------------------------------------------------------

    def validate(self, plan: Sequence[Any], declared_cost: float | None = None) -> SymbolicResult:
        state = set(self.init)
        cost = 0.0
        for index, raw in enumerate(plan, start=1):
            step = _as_step(raw)
            failure = self._check_step(index, step, state)
            if failure is not None:
                reason, message, unsat = failure
                return SymbolicResult(
                    valid=False, steps_checked=index - 1, cost=cost, reason=reason,
                    failed_step=index, action=step.text, line=step.line, message=message,
                    unsatisfied=tuple(unsat), final_state=frozenset(state),
                )
            schema = self.schemas[step.action]
            binding = {p.name: a for p, a in zip(schema.params, step.args)}
            deletes = [self._ground(a, binding) for a in schema.delete]
            adds = [self._ground(a, binding) for a in schema.add]
            state.difference_update(deletes)
            state.update(adds)
            cost += schema.cost if self.counts_costs else 1
        goal_unsat = self.unsatisfied(self.problem.goal, {}, state)
        warnings = []
        n = len(plan)
        if declared_cost is not None and abs(declared_cost - cost) > 1e-9:
            warnings.append(f"the plan file says cost = {declared_cost:g}, the actions cost {cost:g}")
        if goal_unsat:
            listed = ", ".join(atom_text(a) if t else f"(not {atom_text(a)})" for a, t in goal_unsat)
            return SymbolicResult(
                valid=False, steps_checked=n, cost=cost, reason=Reason.GOAL_NOT_REACHED,
                message=f"the goal is not satisfied after {n} steps: {listed}",
                unsatisfied=tuple(goal_unsat), final_state=frozenset(state), warnings=tuple(warnings),
            )
        return SymbolicResult(valid=True, steps_checked=n, cost=cost, final_state=frozenset(state),
                              message="plan valid", warnings=tuple(warnings))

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
        unsat = self.unsatisfied(schema.pre, binding, state)
        if unsat:
            listed = ", ".join(atom_text(a) if t else f"(not {atom_text(a)})" for a, t in unsat)
            return Reason.INAPPLICABLE, (
                f"step {index} {step.text}: unsatisfied precondition: {listed}"), unsat
        return None

    def states(self, plan: Sequence[Any]) -> list[frozenset[GroundAtom]]:
        """The states before step 1, after step 1, ... as far as the plan applies."""
        state = set(self.init)
        out = [frozenset(state)]
        for index, raw in enumerate(plan, start=1):
            step = _as_step(raw)
            if self._check_step(index, step, state) is not None:
                break
            schema = self.schemas[step.action]
            binding = {p.name: a for p, a in zip(schema.params, step.args)}
            state.difference_update(self._ground(a, binding) for a in schema.delete)
            state.update(self._ground(a, binding) for a in schema.add)
            out.append(frozenset(state))
        return out


def validate_symbolic(domain: Domain, problem: Problem, plan: Sequence[Any],
                      declared_cost: float | None = None) -> SymbolicResult:
    """Check ``plan`` (PlanEntry, PlanStep or tuples) against ``domain`` and ``problem``."""
    return SymbolicValidator(domain, problem).validate(plan, declared_cost)
