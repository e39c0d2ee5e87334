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
    atom: Atom
    span: Span | None = _SPAN

    def __str__(self) -> str:
        return f"(not {self.atom})"


class And(Record):
    parts: tuple["Condition", ...] = ()
    span: Span | None = _SPAN

    def __str__(self) -> str:
        return "(and " + " ".join(map(str, self.parts)) + ")"


Condition = Atom | Not | And
Literal = Atom | Not


def literals(condition: Condition) -> tuple[Literal, ...]:
    """The literals of a conjunction, flattened, in source order."""
    if isinstance(condition, And):
        out: list[Literal] = []
        for part in condition.parts:
            out.extend(literals(part))
        return tuple(out)
    return (condition,)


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


class Schema(Record):
    """A lifted action.  ``add``/``delete`` are flat lists of atoms; ``cost`` is the
    constant of ``(increase (total-cost) N)``, 1 when the domain has no costs."""

    name: str
    params: tuple[Parameter, ...]
    pre: Condition
    add: tuple[Atom, ...]
    delete: tuple[Atom, ...]
    cost: int = 1
    span: Span | None = _SPAN


class Domain(Record):
    name: str
    requirements: tuple[str, ...] = ()
    types: tuple[TypeDef, ...] = ()
    constants: tuple[Parameter, ...] = ()
    predicates: tuple[PredicateDef, ...] = ()
    schemas: tuple[Schema, ...] = ()
    uses_costs: bool = False  # declares the (total-cost) function
    span: Span | None = _SPAN

    def schema(self, name: str) -> Schema | None:
        for s in self.schemas:
            if s.name == name:
                return s
        return None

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
    span: Span | None = _SPAN
