"""Build PDDL domains and problems in Python code.

A thin layer over ``ocplan.pddl.ast``: every call builds the AST records the
parser would build (no second representation), and every mistake -- an
undeclared name, a wrong arity, a wrong type, an unknown object, a variable that
is not a parameter -- raises ``InputError`` from the call that made it.

>>> from ocplan.model import DomainBuilder
>>> d = DomainBuilder("cups")
>>> cup, tray = d.types("cup", "tray")
>>> on = d.predicate("on", cup, tray)
>>> with d.action("lift", c=cup, t=tray) as a:
...     a.pre(on(a.c, a.t))
...     a.eff(~on(a.c, a.t))
>>> p = d.problem("p", objects={"c1": cup, "t1": tray}, init=[on("c1", "t1")],
...               goal=[~on("c1", "t1")])
>>> [str(s) for s in p.solve().plan]
['(lift c1 t1)']

Formulas: ``pred(x, ...)`` an atom, ``~f`` its negation, ``f & g``, ``f | g``,
``eq(x, y)``, ``imply(f, g)``, ``exists(type, lambda v: f)``, ``forall(type, lambda
v: f)`` (several variables: a tuple of types and a lambda of as many arguments;
the lambda's argument names name the variables).  Effects: literals,
``when(condition, literal, ...)`` and ``forall(type, lambda v: effect)``.
"""
from __future__ import annotations

import inspect
import os
from typing import Any, Callable, Iterable

from ocplan.errors import InputError
from ocplan.pddl import ast

__all__ = ["DomainBuilder", "ProblemBuilder", "ActionBuilder", "Type", "Var", "Formula",
           "eq", "imply", "exists", "forall", "when"]


class Type:
    """A declared type (``d.type`` / ``d.types``)."""

    def __init__(self, name: str, parent: "Type | None", domain: "DomainBuilder | None") -> None:
        self.name = name
        self.parent = parent
        self._domain = domain

    def ancestors(self) -> list[str]:
        out, t = [], self
        while t is not None:
            out.append(t.name)
            t = t.parent
        if out[-1] != "object":
            out.append("object")
        return out

    def __repr__(self) -> str:
        return f"Type({self.name!r})"


OBJECT = Type("object", None, None)


class Var:
    """A schema parameter or a quantified variable; ``str(v)`` is ``?name``."""

    def __init__(self, name: str, type: Type) -> None:
        self.name = name
        self.type = type
        self.ast = ast.Variable(name)

    def __str__(self) -> str:
        return "?" + self.name

    __repr__ = __str__


class Formula:
    """A condition (or literal) under construction: ``.ast`` is the AST node;
    ``free`` the variables it uses unbound; ``names`` the (object name, type,
    where) uses still to check against a problem's objects."""

    def __init__(self, node: ast.Condition, free: frozenset = frozenset(), names: tuple = ()) -> None:
        self.ast = node
        self.free = free
        self.names = names

    def __invert__(self) -> "Formula":
        n = self.ast
        if isinstance(n, ast.Atom):
            node = ast.Not(n)
        elif isinstance(n, ast.Not):
            node = n.atom
        else:
            node = ast.Negation(n)
        return Formula(node, self.free, self.names)

    def __and__(self, other: "Formula") -> "Formula":
        return _combine(ast.And, "&", (self, other))

    def __or__(self, other: "Formula") -> "Formula":
        return _combine(ast.Or, "|", (self, other))

    def __str__(self) -> str:
        return str(self.ast)

    def __repr__(self) -> str:
        return f"Formula({self.ast})"

    def __bool__(self) -> bool:
        raise InputError(f"a formula has no truth value in Python: {self.ast} "
                         f"(use & | ~ instead of and/or/not)")


class _Effect:
    """A conditional or universal effect: ``when`` / ``forall`` over effects."""

    def __init__(self, params: tuple[Var, ...], conditions: tuple[Formula, ...],
                 literals: tuple[Formula, ...]) -> None:
        self.params = params
        self.conditions = conditions
        self.literals = literals


def _check_formula(x: Any, what: str) -> Formula:
    if not isinstance(x, Formula):
        raise InputError(f"{what}: expected a formula such as on(a.c, a.t), got {x!r}")
    return x


def _combine(cls, word: str, parts: Iterable[Any]) -> Formula:
    fs = [_check_formula(p, f"({word} ...)") for p in parts]
    nodes: list = []
    for f in fs:  # flatten (and (and a b) c)
        nodes.extend(f.ast.parts if isinstance(f.ast, cls) else (f.ast,))
    return Formula(cls(tuple(nodes)), frozenset().union(*(f.free for f in fs)),
                   sum((f.names for f in fs), ()))


def _term(x: Any, expected: Type | None, domain: "DomainBuilder | None", where: str):
    """(term AST, free vars, pending names) for one argument."""
    if isinstance(x, Var):
        if expected is not None and expected.name not in x.type.ancestors():
            raise InputError(f"{where}: {x} is a {x.type.name}, expected a {expected.name}")
        return x.ast, frozenset((x,)), ()
    if isinstance(x, str):
        name = x.lower()
        if domain is not None and name in domain._constants:
            t = domain._constants[name]
            if expected is not None and expected.name not in t.ancestors():
                raise InputError(f"{where}: constant {name!r} is a {t.name}, expected a {expected.name}")
            return ast.Constant(name), frozenset(), ()
        return ast.Constant(name), frozenset(), ((name, expected, where),)
    raise InputError(f"{where}: an argument must be a variable (a.x) or an object name, got {x!r}")


def eq(x: Any, y: Any) -> Formula:
    """``(= x y)``."""
    args = [_term(t, None, None, "(= ...)") for t in (x, y)]
    return Formula(ast.Atom("=", tuple(a[0] for a in args)), args[0][1] | args[1][1],
                   args[0][2] + args[1][2])


def imply(antecedent: Formula, consequent: Formula) -> Formula:
    a = _check_formula(antecedent, "imply")
    c = _check_formula(consequent, "imply")
    return Formula(ast.Imply(a.ast, c.ast), a.free | c.free, a.names + c.names)


def _bind(types: Any, body: Callable, word: str) -> tuple[tuple[Var, ...], Any]:
    ts = types if isinstance(types, (tuple, list)) else (types,)
    for t in ts:
        if not isinstance(t, Type):
            raise InputError(f"{word}: expected a type (or a tuple of types), got {t!r}")
    if not callable(body):
        raise InputError(f"{word}: expected a lambda taking {len(ts)} variable(s), got {body!r}")
    names = [p.name for p in inspect.signature(body).parameters.values()]
    if len(names) != len(ts):
        raise InputError(f"{word}: {len(ts)} type(s) but the lambda takes {len(names)} argument(s)")
    vs = tuple(Var(n.lower(), t) for n, t in zip(names, ts))
    return vs, body(*vs)


def _quantified(cls, word: str, types: Any, body: Callable):
    vs, inner = _bind(types, body, word)
    if isinstance(inner, (list, tuple)) or isinstance(inner, _Effect):
        if word != "forall":
            raise InputError(f"{word}: the body must be a condition")
        return _universal_effect(vs, inner)
    f = _check_formula(inner, word)
    params = tuple(ast.Parameter(v.name, (v.type.name,)) for v in vs)
    return Formula(cls(params, f.ast), f.free - set(vs), f.names)


def exists(types: Any, body: Callable) -> Formula:
    """``(exists (?v - type) BODY)``: ``exists(cup, lambda c: on(c, a.t))``."""
    return _quantified(ast.Exists, "exists", types, body)


def forall(types: Any, body: Callable):
    """``(forall (?v - type) BODY)``.  As an effect, the body is a literal,
    a list of them or a ``when``."""
    return _quantified(ast.ForAll, "forall", types, body)


def when(condition: Formula, *effects: Formula) -> _Effect:
    """``(when CONDITION (and LITERAL ...))``."""
    c = _check_formula(condition, "when")
    lits = tuple(_literal(e, "when") for e in effects)
    if not lits:
        raise InputError("when: give at least one effect literal")
    return _Effect((), (c,), lits)


def _literal(x: Any, where: str) -> Formula:
    f = _check_formula(x, where)
    if not isinstance(f.ast, (ast.Atom, ast.Not)):
        raise InputError(f"{where}: an effect must be a literal such as on(a.c, a.t) or "
                         f"~on(a.c, a.t), got {f.ast}")
    atom = f.ast.atom if isinstance(f.ast, ast.Not) else f.ast
    if atom.predicate == "=":
        raise InputError(f"{where}: '=' cannot be an effect")
    return f


def _universal_effect(vs: tuple[Var, ...], inner: Any) -> _Effect:
    items = inner if isinstance(inner, (list, tuple)) else (inner,)
    if len(items) == 1 and isinstance(items[0], _Effect):
        e = items[0]
        return _Effect(vs + e.params, e.conditions, e.literals)
    if any(isinstance(i, _Effect) for i in items):
        raise InputError("forall: the body is one when(...) or a list of literals")
    return _Effect(vs, (), tuple(_literal(i, "forall") for i in items))


class Predicate:
    """A declared predicate; calling it makes an atom."""

    def __init__(self, name: str, types: tuple[Type, ...], domain: "DomainBuilder") -> None:
        self.name = name
        self.types = types
        self._domain = domain
        self.ast = ast.PredicateDef(name, tuple(ast.Parameter(f"x{i}", (t.name,))
                                                for i, t in enumerate(types)))

    def __call__(self, *args: Any) -> Formula:
        if len(args) != len(self.types):
            raise InputError(f"predicate {self.name!r} takes {len(self.types)} argument(s) "
                             f"({', '.join(t.name for t in self.types)}), got {len(args)}")
        terms, free, names = [], frozenset(), ()
        for i, (x, t) in enumerate(zip(args, self.types)):
            term, f, n = _term(x, t, self._domain, f"argument {i + 1} of {self.name!r}")
            terms.append(term)
            free |= f
            names += n
        return Formula(ast.Atom(self.name, tuple(terms)), free, names)

    def __repr__(self) -> str:
        return f"Predicate({self.name!r})"


class ActionBuilder:
    """One action: parameters as attributes (``a.c``; ``a["c"]`` for a name that
    clashes with a method), ``pre(...)``, ``eff(...)``, ``cost(n)``."""

    def __init__(self, domain: "DomainBuilder", name: str, params: dict[str, Type]) -> None:
        self._domain = domain
        self.name = name
        self.vars: dict[str, Var] = {}
        for pname, t in params.items():
            if not isinstance(t, Type):
                raise InputError(f"action {name!r}: parameter {pname!r} needs a type from "
                                 f"d.type(...), got {t!r}")
            domain._own_type(t, f"action {name!r}, parameter {pname!r}")
            self.vars[pname.lower()] = Var(pname.lower(), t)
        self._pre: list[Formula] = []
        self._add: list[ast.Atom] = []
        self._delete: list[ast.Atom] = []
        self._effects: list[ast.ConditionalEffect] = []
        self._cost = 1
        self._done = False

    def __getattr__(self, key: str) -> Var:
        if key.startswith("_"):
            raise AttributeError(key)
        try:
            return self.__dict__["vars"][key]
        except KeyError:
            raise InputError(f"action {self.__dict__.get('name')!r} has no parameter {key!r} "
                             f"(its parameters: {', '.join(self.vars) or 'none'})") from None

    def __getitem__(self, key: str) -> Var:
        return self.__getattr__(key)

    def _scoped(self, f: Formula, where: str) -> Formula:
        stray = [v for v in f.free if self.vars.get(v.name) is not v]
        if stray:
            raise InputError(f"action {self.name!r}, {where}: {stray[0]} is not a parameter of "
                             f"{self.name!r} (its parameters: {', '.join(self.vars) or 'none'})")
        self._domain._declared(f, f"action {self.name!r}, {where}")
        for name, _t, w in f.names:
            self._domain._unknown_constant(name, f"action {self.name!r}, {where}, {w}")
        return f

    def pre(self, *conditions: Formula) -> None:
        """Add preconditions (a conjunction of all that are given)."""
        for c in conditions:
            self._pre.append(self._scoped(_check_formula(c, f"action {self.name!r}, precondition"),
                                          "precondition"))

    def eff(self, *effects: Any) -> None:
        """Add effects: literals, ``when(...)``, ``forall(type, lambda v: ...)``."""
        for e in effects:
            where = f"action {self.name!r}, effect"
            if isinstance(e, Formula) and isinstance(e.ast, ast.ForAll):
                raise InputError(f"{where}: a forall effect's body must be a literal, a list of "
                                 f"literals or a when(...), got {e.ast.body}")
            if isinstance(e, _Effect):
                bound = set(e.params)
                for f in e.conditions + e.literals:
                    self._scoped(Formula(f.ast, f.free - bound, f.names), "effect")
                params = tuple(ast.Parameter(v.name, (v.type.name,)) for v in e.params)
                cond = (e.conditions[0].ast if len(e.conditions) == 1
                        else ast.And(tuple(c.ast for c in e.conditions)))
                add = tuple(f.ast for f in e.literals if isinstance(f.ast, ast.Atom))
                dele = tuple(f.ast.atom for f in e.literals if isinstance(f.ast, ast.Not))
                self._effects.append(ast.ConditionalEffect(params, cond, add, dele))
                continue
            f = self._scoped(_literal(e, where), "effect")
            if isinstance(f.ast, ast.Not):
                self._delete.append(f.ast.atom)
            else:
                self._add.append(f.ast)

    def cost(self, n: int) -> "ActionBuilder":
        """The action's cost, ``(increase (total-cost) n)``."""
        if not isinstance(n, int) or isinstance(n, bool) or n < 0:
            raise InputError(f"action {self.name!r}: a cost is a non-negative integer, got {n!r}")
        self._cost = n
        return self

    def schema(self) -> ast.Schema:
        parts = tuple(f.ast for f in self._pre)
        pre = parts[0] if len(parts) == 1 and not isinstance(parts[0], (ast.Atom, ast.Not)) \
            else ast.And(parts)
        return ast.Schema(self.name, tuple(ast.Parameter(v.name, (v.type.name,))
                                           for v in self.vars.values()),
                          pre, tuple(self._add), tuple(self._delete), self._cost,
                          tuple(self._effects))

    def done(self) -> "ActionBuilder":
        """Add the action to the domain (``with`` does it at the end of the block)."""
        if not self._done:
            if not self._add and not self._delete and not self._effects:
                raise InputError(f"action {self.name!r} has no effect")
            self._done = True
            self._domain._schemas[self.name] = self
        return self

    def __enter__(self) -> "ActionBuilder":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.done()


class DomainBuilder:
    """A domain built in code.  ``build()`` (or ``.ast``) is the ``ast.Domain``."""

    def __init__(self, name: str) -> None:
        self.name = _name(name, "a domain name")
        self._types: dict[str, Type] = {}
        self._constants: dict[str, Type] = {}
        self._predicates: dict[str, Predicate] = {}
        self._schemas: dict[str, ActionBuilder] = {}
        self._physics: dict | None = None
        self.object = OBJECT

    def physics(self, mapping: dict) -> None:
        """Declare the domain's physics.json mapping (a dict in the format of
        ``ocplan/validate/mapping.py``), checked now against the domain so far;
        ``write`` writes it beside the domain."""
        from ocplan.validate.mapping import mapping_from_json

        if not isinstance(mapping, dict):
            raise InputError(f"physics: expected a dict in the physics.json format, got {mapping!r}")
        mapping_from_json(mapping, f"<physics of {self.name}>", self.build())
        self._physics = mapping

    # declarations ---------------------------------------------------------
    def _own_type(self, t: Type, where: str) -> None:
        if t is not OBJECT and self._types.get(t.name) is not t:
            raise InputError(f"{where}: type {t.name!r} is not declared in domain {self.name!r}")

    def type(self, name: str, parent: Type | str | None = None) -> Type:
        """Declare a type (a subtype of ``parent``, default ``object``)."""
        name = _name(name, "a type name")
        if name in self._types or name == "object":
            raise InputError(f"type {name!r} is declared twice")
        if isinstance(parent, str):
            p = OBJECT if parent.lower() == "object" else self._types.get(parent.lower())
            if p is None:
                raise InputError(f"type {name!r}: parent type {parent!r} is not declared")
            parent = p
        elif parent is None:
            parent = OBJECT
        elif isinstance(parent, Type):
            self._own_type(parent, f"type {name!r}")
        else:
            raise InputError(f"type {name!r}: the parent must be a type, got {parent!r}")
        t = self._types[name] = Type(name, parent, self)
        return t

    def types(self, *names: str, parent: Type | str | None = None) -> tuple[Type, ...]:
        """Declare several types with the same parent."""
        return tuple(self.type(n, parent) for n in names)

    def constant(self, name: str, type: Type) -> str:
        """Declare a domain constant; returns its name, usable as an argument."""
        name = _name(name, "a constant name")
        if not isinstance(type, Type):
            raise InputError(f"constant {name!r}: expected a type, got {type!r}")
        self._own_type(type, f"constant {name!r}")
        if name in self._constants:
            raise InputError(f"constant {name!r} is declared twice")
        self._constants[name] = type
        return name

    def predicate(self, name: str, *types: Type) -> Predicate:
        """Declare a predicate with the types of its arguments."""
        name = _name(name, "a predicate name")
        if name in self._predicates:
            raise InputError(f"predicate {name!r} is declared twice")
        for i, t in enumerate(types):
            if not isinstance(t, Type):
                raise InputError(f"predicate {name!r}: argument {i + 1} must be a type, got {t!r}")
            self._own_type(t, f"predicate {name!r}")
        p = self._predicates[name] = Predicate(name, tuple(types), self)
        return p

    def action(self, name: str, params: dict[str, Type] | None = None, *,
               pre: Callable | None = None, eff: Callable | None = None,
               cost: int | None = None, **kw_params: Type) -> ActionBuilder:
        """``with d.action("pick", c=cup) as a: a.pre(...); a.eff(...)``, or in one
        call ``d.action("pick", {"c": cup}, pre=lambda a: [...], eff=lambda a: [...])``."""
        name = _name(name, "an action name")
        if name in self._schemas:
            raise InputError(f"action {name!r} is declared twice")
        a = ActionBuilder(self, name, {**(params or {}), **kw_params})
        if cost is not None:
            a.cost(cost)
        if pre is not None:
            a.pre(*_listify(pre(a)))
        if eff is not None:
            a.eff(*_listify(eff(a)))
            a.done()
        return a

    def _declared(self, f: Formula, where: str) -> None:
        for n in _walk(f.ast):
            if isinstance(n, ast.Atom) and n.predicate != "=" and n.predicate not in self._predicates:
                raise InputError(f"{where}: predicate {n.predicate!r} is not declared in domain "
                                 f"{self.name!r}")

    def _unknown_constant(self, name: str, where: str) -> None:
        if name not in self._constants:
            raise InputError(f"{where}: {name!r} is not a constant of domain {self.name!r} "
                             f"(use a parameter, or declare it with d.constant)")

    # results --------------------------------------------------------------
    def build(self) -> ast.Domain:
        """The ``ast.Domain``."""
        schemas = tuple(a.schema() for a in self._schemas.values())
        uses_costs = any(s.cost != 1 for s in schemas)
        return ast.Domain(
            self.name, _requirements(schemas, uses_costs, bool(self._types)),
            tuple(ast.TypeDef(t.name, t.parent.name) for t in self._types.values()),
            tuple(ast.Parameter(n, (t.name,)) for n, t in self._constants.items()),
            tuple(p.ast for p in self._predicates.values()), schemas, uses_costs)

    @property
    def ast(self) -> ast.Domain:
        return self.build()

    def pddl(self) -> str:
        """The domain as canonical PDDL (``ocplan.pddl.writer``)."""
        from ocplan.pddl.writer import write_domain

        return write_domain(self.build())

    def check(self) -> ast.Domain:
        """Parse ``pddl()`` back with ocplan's parser (its checks on the whole
        domain); returns the parsed domain."""
        from ocplan.pddl.parser import parse_domain

        return parse_domain(self.pddl(), f"<domain {self.name}>")

    def write(self, directory: str | os.PathLike, filename: str = "domain.pddl") -> str:
        """Write ``pddl()`` into ``directory``; returns the path."""
        os.makedirs(directory, exist_ok=True)
        path = os.path.join(os.fspath(directory), filename)
        with open(path, "w") as f:
            f.write(self.pddl())
        if self._physics is not None:
            import json

            with open(os.path.join(os.fspath(directory), "physics.json"), "w") as f:
                json.dump(self._physics, f, indent=1)
                f.write("\n")
        return path

    def problem(self, name: str, objects: dict[str, Type] | None = None,
                init: Iterable[Formula] = (), goal: Any = ()) -> "ProblemBuilder":
        """A problem of this domain: ``objects`` name -> type, ``init`` ground
        atoms, ``goal`` a formula or a list of them (a conjunction)."""
        return ProblemBuilder(self, name, objects or {}, init, goal)


class ProblemBuilder:
    """A problem; ``build()`` (or ``.ast``) is the ``ast.Problem``."""

    def __init__(self, domain: DomainBuilder, name: str, objects: dict[str, Type],
                 init: Iterable[Formula], goal: Any) -> None:
        self.domain = domain
        self.name = _name(name, "a problem name")
        self.objects: dict[str, Type] = {}
        for oname, t in objects.items():
            oname = _name(oname, "an object name")
            if not isinstance(t, Type):
                raise InputError(f"problem {self.name!r}: object {oname!r} needs a type, got {t!r}")
            domain._own_type(t, f"problem {self.name!r}, object {oname!r}")
            if oname in domain._constants:
                raise InputError(f"problem {self.name!r}: object {oname!r} is a constant of the domain")
            self.objects[oname] = t
        self._init: list[ast.Atom] = []
        self._goal: list[Formula] = []
        self.init(*_listify(init))
        self.goal(*_listify(goal))

    def _ground(self, f: Formula, where: str) -> Formula:
        self.domain._declared(f, f"problem {self.name!r}, {where}")
        if f.free:
            v = next(iter(f.free))
            raise InputError(f"problem {self.name!r}, {where}: {v} is a variable; use object names")
        for name, t, w in f.names:
            if name not in self.objects:
                raise InputError(f"problem {self.name!r}, {where}, {w}: unknown object {name!r} "
                                 f"(objects: {', '.join(self.objects) or 'none'})")
            if t is not None and t.name not in self.objects[name].ancestors():
                raise InputError(f"problem {self.name!r}, {where}, {w}: {name!r} is a "
                                 f"{self.objects[name].name}, expected a {t.name}")
        return f

    def init(self, *atoms: Formula) -> "ProblemBuilder":
        """Add true atoms to the initial state (everything else is false)."""
        for a in atoms:
            f = self._ground(_check_formula(a, f"problem {self.name!r}, init"), "init")
            if not isinstance(f.ast, ast.Atom) or f.ast.predicate == "=":
                raise InputError(f"problem {self.name!r}, init: {f.ast} is not a positive atom "
                                 f"(the initial state lists the true atoms)")
            self._init.append(f.ast)
        return self

    def goal(self, *conditions: Formula) -> "ProblemBuilder":
        """Add goal conditions (a conjunction)."""
        for c in conditions:
            self._goal.append(self._ground(_check_formula(c, f"problem {self.name!r}, goal"), "goal"))
        return self

    def build(self) -> ast.Problem:
        parts = tuple(f.ast for f in self._goal)
        goal = parts[0] if len(parts) == 1 and not isinstance(parts[0], (ast.Atom, ast.Not)) \
            else ast.And(parts)
        dom = self.domain.build()
        return ast.Problem(self.name, self.domain.name,
                           tuple(ast.Parameter(n, (t.name,)) for n, t in self.objects.items()),
                           tuple(self._init), goal,
                           "minimize (total-cost)" if dom.uses_costs else None)

    @property
    def ast(self) -> ast.Problem:
        return self.build()

    def pddl(self) -> str:
        from ocplan.pddl.writer import write_problem

        return write_problem(self.build())

    def write(self, directory: str | os.PathLike, filename: str | None = None) -> str:
        os.makedirs(directory, exist_ok=True)
        path = os.path.join(os.fspath(directory), filename or f"{self.name}.pddl")
        with open(path, "w") as f:
            f.write(self.pddl())
        return path

    def solve(self, **options: Any):
        """``ocplan.api.solve`` on the ASTs (options as there); a ``SolveResult``."""
        from ocplan.api import solve

        return solve(self.build(), self.domain.build(), **options)

    def validate(self, plan: Any, *, physics: bool = False, render_dir: str | os.PathLike | None = None,
                 **options: Any):
        """Validate a plan (a ``Plan``, or steps as ``(action, arg, ...)`` tuples).
        Symbolically (``ocplan.validate.validate_symbolic``): a ``SymbolicResult``.
        With ``physics``, also by the PyBullet replay with the domain's
        ``d.physics(...)`` mapping (``ocplan.validate.validate_plan``; ``render_dir``
        and ``options`` as there): a ``ValidationReport``."""
        if plan is None:
            raise InputError(f"problem {self.name!r}: no plan to validate")
        steps = list(getattr(plan, "steps", plan))
        dom, prob = self.domain.build(), self.build()
        if not physics:
            from ocplan.validate.symbolic import validate_symbolic

            return validate_symbolic(dom, prob, steps)
        from ocplan.validate import validate_plan
        from ocplan.validate.mapping import mapping_from_json

        mapping = options.pop("mapping", None)
        if mapping is None:
            if self.domain._physics is None:
                raise InputError(f"domain {self.domain.name!r} has no physics mapping: declare it "
                                 f"with d.physics({{...}}) (format: ocplan/validate/mapping.py)")
            mapping = mapping_from_json(self.domain._physics, f"<physics of {self.domain.name}>", dom)
        return validate_plan(dom, prob, steps, physics=True, mapping=mapping,
                             render_dir=render_dir, **options)


# helpers ------------------------------------------------------------------

def _name(name: Any, what: str) -> str:
    import re

    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z][A-Za-z0-9_-]*", name):
        raise InputError(f"{what} must be a PDDL name (a letter, then letters, digits, - or _), "
                         f"got {name!r}")
    return name.lower()


def _listify(x: Any) -> tuple:
    if x is None:
        return ()
    if isinstance(x, (list, tuple)):
        return tuple(x)
    return (x,)


def _walk(cond: ast.Condition):
    yield cond
    if isinstance(cond, (ast.And, ast.Or)):
        for p in cond.parts:
            yield from _walk(p)
    elif isinstance(cond, ast.Not):
        yield cond.atom
    elif isinstance(cond, ast.Negation):
        yield from _walk(cond.body)
    elif isinstance(cond, ast.Imply):
        yield from _walk(cond.antecedent)
        yield from _walk(cond.consequent)
    elif isinstance(cond, (ast.Exists, ast.ForAll)):
        yield from _walk(cond.body)


def _requirements(schemas, uses_costs: bool, typed: bool) -> tuple[str, ...]:
    nodes = [n for s in schemas for n in _walk(s.pre)]
    nodes += [n for s in schemas for e in s.effects for n in _walk(e.condition)]
    kinds = {type(n) for n in nodes}
    req = [":strips"]
    if typed:
        req.append(":typing")
    if ast.Not in kinds or ast.Negation in kinds:
        req.append(":negative-preconditions")
    if any(isinstance(n, ast.Atom) and n.predicate == "=" for n in nodes):
        req.append(":equality")
    if ast.Or in kinds or ast.Imply in kinds:
        req.append(":disjunctive-preconditions")
    if ast.Exists in kinds:
        req.append(":existential-preconditions")
    if ast.ForAll in kinds:
        req.append(":universal-preconditions")
    if any(s.effects for s in schemas):
        req.append(":conditional-effects")
    if uses_costs:
        req.append(":action-costs")
    return tuple(req)
