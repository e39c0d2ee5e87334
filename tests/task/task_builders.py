"""Small helpers that build PDDL ASTs in code, so the instantiation tests do
not depend on the parser.  ``atom("on ?x b")`` is ``(on ?x b)``; a leading
``not `` makes a negative literal; ``params("?x ?y - block ?h - (either a b)")``
reads a typed list."""
from __future__ import annotations

from ocplan.pddl.ast import (And, Atom, Constant, Domain, Not, Parameter, PredicateDef, Problem,
                             Schema, TypeDef, Variable)


def atom(text: str):
    words = text.split()
    negated = words[0] == "not"
    if negated:
        words = words[1:]
    args = tuple(Variable(w[1:]) if w.startswith("?") else Constant(w) for w in words[1:])
    a = Atom(words[0], args)
    return Not(a) if negated else a


def params(text: str) -> tuple[Parameter, ...]:
    """``"?x ?y - block ?z"``: names before ``- TYPE`` get TYPE; ``(either a b)``
    is written ``either:a,b``."""
    out: list[Parameter] = []
    pending: list[str] = []
    words = text.split()
    i = 0
    while i < len(words):
        w = words[i]
        if w == "-":
            t = words[i + 1]
            types = tuple(t[len("either:"):].split(",")) if t.startswith("either:") else (t,)
            out.extend(Parameter(n.lstrip("?"), types) for n in pending)
            pending = []
            i += 2
            continue
        pending.append(w)
        i += 1
    out.extend(Parameter(n.lstrip("?")) for n in pending)
    return tuple(out)


def schema(name: str, parameters: str, pre: list[str], add: list[str] = (),
           delete: list[str] = (), cost: int = 1) -> Schema:
    return Schema(name, params(parameters), And(tuple(atom(p) for p in pre)),
                  tuple(atom(a) for a in add), tuple(atom(d) for d in delete), cost)


def types(*pairs: str) -> tuple[TypeDef, ...]:
    """``types("block - object", "cup - block")``."""
    out = []
    for p in pairs:
        name, _, parent = (w.strip() for w in p.partition("-"))
        out.append(TypeDef(name, parent or "object"))
    return tuple(out)


def domain(schemas: list[Schema], *, name: str = "d", typedefs=(), constants: str = "",
           predicates: dict[str, str] | None = None, uses_costs: bool = False) -> Domain:
    preds = tuple(PredicateDef(n, params(p)) for n, p in (predicates or {}).items())
    return Domain(name=name, types=tuple(typedefs), constants=params(constants),
                  predicates=preds, schemas=tuple(schemas), uses_costs=uses_costs)


def problem(objects: str, init: list[str], goal: list[str], *, metric: str | None = None,
            name: str = "p", domain_name: str = "d") -> Problem:
    return Problem(name=name, domain=domain_name, objects=params(objects),
                   init=tuple(atom(a) for a in init), goal=And(tuple(atom(g) for g in goal)),
                   metric=metric)
