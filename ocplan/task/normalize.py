"""ADL normalisation on the lifted level: formulas -> the join's conjunctions.

The join of ``ocplan.task.reachability`` needs conjunctions of literals.  An
ADL formula gets there in three steps, as in Fast Downward's translator:

1. **Negation normal form** (``nnf``): ``imply`` is rewritten as ``or``, and
   negation is pushed down to the atoms (``not forall`` = ``exists not`` ...).
2. **Existentials become parameters**: an ``exists`` that is not under a
   ``forall`` binds new variables of the action (of the conditional effect,
   of the rule), renamed apart.  ``(exists (?x) (p ?x))`` costs one operator
   per witness instead of a disjunction over every object.
3. **Disjunctive normal form, bounded** (``split``): an ``or`` splits the
   action (effect, rule) into one copy per disjunct, as long as the copies
   stay few (``MAX_SPLIT``).  Larger disjunctions and every ``forall`` stay in
   the conjunction as *complex* parts: the ground level
   (``ocplan.task.formulas``) expands them over the objects and turns what is
   not a conjunction of literals into auxiliary derived facts.

So each normalised piece is a ``Conjunct``: extra variables, literals for the
join, and the complex parts to ground.
"""
from __future__ import annotations

from ocplan.errors import UnsupportedFeature
from ocplan.pddl.ast import (And, Atom, Condition, Constant, Exists, ForAll, Imply, Negation,
                             Not, Or, Parameter, Variable)
from ocplan.records import Record

# An action (effect, rule) is split into at most this many copies by its
# disjunctions; beyond, the disjunction is compiled on the ground level.
MAX_SPLIT = 16


class Conjunct(Record):
    """One disjunct of a normalised condition: ``exists params: literals and complex``."""

    params: tuple[Parameter, ...]   # new variables (existentials made parameters)
    literals: tuple                 # Atom / Not, for the join
    complex: tuple                  # NNF formulas (forall, or) grounded later


def nnf(cond: Condition, negated: bool = False) -> Condition:
    """``cond`` (negated if asked) with only Atom, Not(atom), And, Or, Exists, ForAll."""
    if isinstance(cond, Atom):
        return Not(cond, cond.span) if negated else cond
    if isinstance(cond, Not):
        return cond.atom if negated else cond
    if isinstance(cond, Negation):
        return nnf(cond.body, not negated)
    if isinstance(cond, Imply):
        return nnf(Or((Negation(cond.antecedent), cond.consequent), cond.span), negated)
    if isinstance(cond, (And, Or)):
        parts = tuple(nnf(p, negated) for p in cond.parts)
        return (Or if isinstance(cond, And) == negated else And)(parts, cond.span)
    if isinstance(cond, (Exists, ForAll)):
        body = nnf(cond.body, negated)
        return (ForAll if isinstance(cond, Exists) == negated else Exists)(
            cond.params, body, cond.span)
    raise UnsupportedFeature(f"unsupported condition {cond}", getattr(cond, "span", None))


def substitute(cond: Condition, mapping: dict) -> Condition:
    """``cond`` with variables renamed or bound (``mapping``: name -> Term);
    variables bound by an inner quantifier are left alone."""
    if not mapping:
        return cond
    if isinstance(cond, Atom):
        return Atom(cond.predicate, tuple(mapping.get(t.name, t) if isinstance(t, Variable)
                                          else t for t in cond.args), cond.span)
    if isinstance(cond, Not):
        return Not(substitute(cond.atom, mapping), cond.span)
    if isinstance(cond, Negation):
        return Negation(substitute(cond.body, mapping), cond.span)
    if isinstance(cond, Imply):
        return Imply(substitute(cond.antecedent, mapping), substitute(cond.consequent, mapping),
                     cond.span)
    if isinstance(cond, (And, Or)):
        return cond.__class__(tuple(substitute(p, mapping) for p in cond.parts), cond.span)
    inner = {k: v for k, v in mapping.items() if all(p.name != k for p in cond.params)}
    return cond.__class__(cond.params, substitute(cond.body, inner), cond.span)


class Fresh:
    """New variable names, apart from every PDDL name (``?x`` -> ``x#3``)."""

    def __init__(self) -> None:
        self.count = 0

    def rename(self, params: tuple[Parameter, ...]) -> tuple[tuple[Parameter, ...], dict]:
        new, mapping = [], {}
        for p in params:
            self.count += 1
            name = f"{p.name.split('#')[0]}#{self.count}"
            new.append(Parameter(name, p.types, p.span))
            mapping[p.name] = Variable(name, p.span)
        return tuple(new), mapping


def split(cond: Condition, fresh: Fresh) -> list[Conjunct]:
    """The disjuncts of ``cond`` (any formula), existentials lifted; [] if false."""
    return [Conjunct(tuple(p), tuple(dict.fromkeys(lits)), tuple(cx))
            for p, lits, cx in _dnf(nnf(cond), fresh)]


def _dnf(c: Condition, fresh: Fresh) -> list[tuple[list, list, list]]:
    """A list of (params, literals, complex) disjuncts of the NNF formula ``c``."""
    if isinstance(c, (Atom, Not)):
        return [([], [c], [])]
    if isinstance(c, ForAll):
        return [([], [], [c])]
    if isinstance(c, Exists):
        params, mapping = fresh.rename(c.params)
        return [(list(params) + p, lits, cx)
                for p, lits, cx in _dnf(substitute(c.body, mapping), fresh)]
    if isinstance(c, Or):
        out = []
        for part in c.parts:
            out.extend(_dnf(part, fresh))
            if len(out) > MAX_SPLIT:
                return [([], [], [c])]
        return out  # (or) with no parts: false, no disjunct
    assert isinstance(c, And)
    out = [([], [], [])]
    for part in c.parts:
        alternatives = _dnf(part, fresh)
        if len(out) * len(alternatives) > MAX_SPLIT:
            out = [(p, lits, cx + [part]) for p, lits, cx in out]
            continue
        out = [(p1 + p2, l1 + l2, c1 + c2) for p1, l1, c1 in out for p2, l2, c2 in alternatives]
    return out


def atoms_with_polarity(cond: Condition, negated: bool = False):
    """(atom, negated) for every atom of ``cond``, polarity as in its NNF."""
    stack = [(cond, negated)]
    while stack:
        c, neg = stack.pop()
        if isinstance(c, Atom):
            yield c, neg
        elif isinstance(c, Not):
            yield c.atom, not neg
        elif isinstance(c, Negation):
            stack.append((c.body, not neg))
        elif isinstance(c, Imply):
            stack.append((c.antecedent, not neg))
            stack.append((c.consequent, neg))
        elif isinstance(c, (And, Or)):
            stack.extend((p, neg) for p in c.parts)
        else:
            stack.append((c.body, neg))


def ground_term(term, binding: dict) -> str:
    return term.name if isinstance(term, Constant) else binding[term.name]
