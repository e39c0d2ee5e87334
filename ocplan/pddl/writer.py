"""AST -> canonical PDDL text.  ``parse(write(x)) == x`` for every tree the
parser produces (spans aside), which the round-trip tests check."""
from __future__ import annotations

from ocplan.pddl import ast


def _typed(params: tuple[ast.Parameter, ...], prefix: str = "") -> str:
    # A bare name takes the type of the next "- T" in PDDL, so write "- object"
    # explicitly unless every name is untyped.
    untyped = all(p.types == ("object",) for p in params)
    parts = []
    for p in params:
        name = prefix + p.name
        if untyped:
            parts.append(name)
        elif len(p.types) == 1:
            parts.append(f"{name} - {p.types[0]}")
        else:
            parts.append(f"{name} - (either {' '.join(p.types)})")
    return " ".join(parts)


def write_condition(cond: ast.Condition) -> str:
    return str(cond)


def write_domain(domain: ast.Domain) -> str:
    out = [f"(define (domain {domain.name})"]
    if domain.requirements:
        out.append(f"  (:requirements {' '.join(domain.requirements)})")
    if domain.types:
        out.append("  (:types " + " ".join(f"{t.name} - {t.parent}" for t in domain.types) + ")")
    if domain.constants:
        out.append(f"  (:constants {_typed(domain.constants)})")
    preds = " ".join(
        f"({p.name}{' ' if p.params else ''}{_typed(p.params, '?')})" for p in domain.predicates)
    out.append(f"  (:predicates {preds})")
    functions = ["(total-cost)"] if domain.uses_costs else []
    functions += [f"({f.name}{' ' if f.params else ''}{_typed(f.params, '?')})"
                  for f in domain.functions]
    if functions:
        out.append(f"  (:functions {' - number '.join(functions)} - number)")
    for ax in domain.axioms:
        out.append(f"  (:derived ({ax.predicate}"
                   f"{' ' if ax.params else ''}{_typed(ax.params, '?')}) {write_condition(ax.body)})")
    for s in domain.schemas:
        out.append(f"  (:action {s.name}")
        out.append(f"    :parameters ({_typed(s.params, '?')})")
        out.append(f"    :precondition {write_condition(s.pre)}")
        out.append(f"    :effect (and {' '.join(_effects(s, domain.uses_costs))}))")
    out.append(")")
    return "\n".join(out) + "\n"


def _literals(add, delete) -> list[str]:
    return [str(a) for a in add] + [f"(not {a})" for a in delete]


def _effects(s: ast.Schema, uses_costs: bool) -> list[str]:
    """The parts of a schema's effect: literals, conditional and universal
    effects, the cost."""
    parts = _literals(s.add, s.delete)
    for e in s.effects:
        text = f"(and {' '.join(_literals(e.add, e.delete))})"
        if not (isinstance(e.condition, ast.And) and not e.condition.parts):
            text = f"(when {write_condition(e.condition)} {text})"
        if e.params:
            text = f"(forall ({_typed(e.params, '?')}) {text})"
        parts.append(text)
    if uses_costs and s.cost_function is not None:
        parts.append(f"(increase (total-cost) {s.cost_function})")
    elif uses_costs and s.cost:
        parts.append(f"(increase (total-cost) {s.cost})")
    return parts


def write_problem(problem: ast.Problem) -> str:
    out = [f"(define (problem {problem.name})", f"  (:domain {problem.domain})"]
    if problem.requirements:
        out.append(f"  (:requirements {' '.join(problem.requirements)})")
    if problem.objects:
        out.append(f"  (:objects {_typed(problem.objects)})")
    out.append("  (:init")
    out.extend(f"    {a}" for a in problem.init)
    out.extend(f"    (= {v.term} {v.value})" for v in problem.functions)
    out.append("  )")
    out.append(f"  (:goal {write_condition(problem.goal)})")
    if problem.metric:
        out.append(f"  (:metric {problem.metric})")
    out.append(")")
    return "\n".join(out) + "\n"
