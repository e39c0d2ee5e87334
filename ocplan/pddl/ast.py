"""Immutable PDDL syntax tree.

Every node is an immutable record (``ocplan.records``, declared like a frozen
dataclass but cheaper to import); collections are tuples (source order kept, so
everything derived from the tree is deterministic).  Names are lower-case.  A
node's ``span`` (where it was written) is ignored by ``==`` and ``hash``, so a
tree parsed from a file equals the same tree built in code or re-parsed after
``ocplan.pddl.writer`` printed it.
"""
from __future__ import annotations

from ocplan.errors import Span
from ocplan.records import Record, field

_SPAN = field(default=None, compare=False, repr=False)


class Variable(Record):
    """A schema parameter, stored without its leading ``?``."""

    name: str
    span: Span | None = _SPAN

    def __str__(self) -> str:
        return "?" + self.name


class Constant(Record):
    """An object or domain constant used as a term."""

    name: str
    span: Span | None = _SPAN

    def __str__(self) -> str:
        return self.name


Term = Variable | Constant


class Atom(Record):
    """``(predicate term ...)``; equality is the predicate ``=``."""

    predicate: str
    args: tuple[Term, ...] = ()
    span: Span | None = _SPAN

    def __str__(self) -> str:
        return "(" + " ".join([self.predicate, *map(str, self.args)]) + ")"


class Not(Record):
    """``(not (pred ...))``: a negated atom (a literal)."""

    atom: Atom
    span: Span | None = _SPAN

    def __str__(self) -> str:
        return f"(not {self.atom})"


class Negation(Record):
    """``(not FORMULA)`` over a compound formula (``Not`` negates an atom)."""

    body: "Condition"
    span: Span | None = _SPAN

    def __str__(self) -> str:
        return f"(not {self.body})"


class And(Record):
    parts: tuple["Condition", ...] = ()
    span: Span | None = _SPAN

    def __str__(self) -> str:
        return "(and " + " ".join(map(str, self.parts)) + ")"


class Or(Record):
    parts: tuple["Condition", ...] = ()
    span: Span | None = _SPAN

    def __str__(self) -> str:
        return "(or " + " ".join(map(str, self.parts)) + ")"


class Imply(Record):
    antecedent: "Condition"
    consequent: "Condition"
    span: Span | None = _SPAN

    def __str__(self) -> str:
        return f"(imply {self.antecedent} {self.consequent})"


def _quantifier_text(word: str):
    def text(self) -> str:
        return f"({word} ({_typed_vars(self.params)}) {self.body})"
    return text


class Exists(Record):
    """``(exists (?x - t ...) BODY)``; ``params`` are the bound variables."""

    params: tuple["Parameter", ...]
    body: "Condition"
    span: Span | None = _SPAN
    __str__ = _quantifier_text("exists")


class ForAll(Record):
    """``(forall (?x - t ...) BODY)``; as ``Exists``."""

    params: tuple["Parameter", ...]
    body: "Condition"
    span: Span | None = _SPAN
    __str__ = _quantifier_text("forall")


Condition = Atom | Not | Negation | And | Or | Imply | Exists | ForAll
Literal = Atom | Not


def _typed_vars(params) -> str:
    return " ".join(f"?{p.name} - {p.types[0]}" if len(p.types) == 1
                    else f"?{p.name} - (either {' '.join(p.types)})" for p in params)


def literals(condition: Condition) -> tuple[Literal, ...]:
    """The literals of a conjunction, flattened, in source order.  Only for a
    conjunction of literals (see ``is_conjunction``)."""
    if isinstance(condition, And):
        out: list[Literal] = []
        for part in condition.parts:
            out.extend(literals(part))
        return tuple(out)
    return (condition,)


def is_conjunction(condition: Condition) -> bool:
    """Is ``condition`` a (nested) conjunction of literals, i.e. STRIPS?"""
    stack = [condition]
    while stack:
        c = stack.pop()
        if isinstance(c, And):
            stack.extend(c.parts)
        elif not isinstance(c, (Atom, Not)):
            return False
    return True


class Parameter(Record):
    """A typed name: a schema parameter, a predicate argument, an object or a
    constant.  ``types`` has one entry, or several for ``(either t1 t2)``."""

    name: str
    types: tuple[str, ...] = ("object",)
    span: Span | None = _SPAN


class TypeDef(Record):
    name: str
    parent: str = "object"
    span: Span | None = _SPAN


class PredicateDef(Record):
    name: str
    params: tuple[Parameter, ...] = ()
    span: Span | None = _SPAN


class ConditionalEffect(Record):
    """``(forall (?v ...) (when CONDITION (and LITERAL ...)))``, nesting flattened:
    for every binding of ``params`` under which ``condition`` holds in the state
    before the step, the atoms are added and deleted.  A universal effect
    without ``when`` has the condition ``(and)``."""

    params: tuple[Parameter, ...]
    condition: Condition
    add: tuple[Atom, ...]
    delete: tuple[Atom, ...]
    span: Span | None = _SPAN


class Schema(Record):
    """A lifted action.  ``add``/``delete`` are the flat lists of unconditional
    atoms; ``effects`` the conditional and universal ones.  ``cost`` is the
    constant of ``(increase (total-cost) N)``, 1 when the domain has no costs;
    with ``(increase (total-cost) (f ?x ...))`` it is 0 and ``cost_function``
    is the term ``(f ?x ...)``, whose value the problem's init gives."""

    name: str
    params: tuple[Parameter, ...]
    pre: Condition
    add: tuple[Atom, ...]
    delete: tuple[Atom, ...]
    cost: int = 1
    effects: tuple[ConditionalEffect, ...] = ()
    cost_function: Atom | None = None
    span: Span | None = _SPAN


class Axiom(Record):
    """``(:derived (predicate ?x - t ...) BODY)``: the atom holds in a state
    exactly when it follows from the rules of its predicate (stratified)."""

    predicate: str
    params: tuple[Parameter, ...]
    body: Condition
    span: Span | None = _SPAN


class FunctionValue(Record):
    """``(= (f a b) 3)`` in a problem's init: the value of a static numeric term."""

    term: Atom
    value: int
    span: Span | None = _SPAN


class Domain(Record):
    name: str
    requirements: tuple[str, ...] = ()
    types: tuple[TypeDef, ...] = ()
    constants: tuple[Parameter, ...] = ()
    predicates: tuple[PredicateDef, ...] = ()
    schemas: tuple[Schema, ...] = ()
    uses_costs: bool = False  # declares the (total-cost) function
    functions: tuple[PredicateDef, ...] = ()  # numeric functions besides total-cost
    axioms: tuple[Axiom, ...] = ()
    span: Span | None = _SPAN
    warnings: tuple[str, ...] = field(default=(), compare=False, repr=False)

    def schema(self, name: str) -> Schema | None:
        for s in self.schemas:
            if s.name == name:
                return s
        return None

    def is_strips(self) -> bool:
        """No construct beyond STRIPS with negation and equality: the fast path."""
        return not self.axioms and all(
            not s.effects and is_conjunction(s.pre)
            for s in self.schemas)

    def predicate(self, name: str) -> PredicateDef | None:
        for p in self.predicates:
            if p.name == name:
                return p
        return None

    def supertypes(self) -> dict[str, tuple[str, ...]]:
        """Each type -> itself and all its ancestors, ``object`` last."""
        parent = {t.name: t.parent for t in self.types}
        out: dict[str, tuple[str, ...]] = {"object": ("object",)}
        for name in parent:
            chain = [name]
            seen = {name}
            cur = name
            while cur in parent and parent[cur] != cur:
                cur = parent[cur]
                if cur in seen:
                    break
                chain.append(cur)
                seen.add(cur)
            if chain[-1] != "object":
                chain.append("object")
            out[name] = tuple(chain)
        return out


class Problem(Record):
    name: str
    domain: str
    objects: tuple[Parameter, ...] = ()
    init: tuple[Atom, ...] = ()
    goal: Condition = And(())
    metric: str | None = None  # "minimize (total-cost)" or None
    requirements: tuple[str, ...] = ()
    functions: tuple[FunctionValue, ...] = ()  # static numeric values of the init
    span: Span | None = _SPAN
    warnings: tuple[str, ...] = field(default=(), compare=False, repr=False)
