"""s-expressions -> AST, with the semantic checks a user needs to hear about.

Supported: STRIPS with typing (``either`` too), constants, negation and
equality; ADL conditions (``and or not imply exists forall``) in
preconditions, goals, effect conditions and ``:derived`` rules; conditional
and universal effects; action costs, constant or a static numeric function
(``(increase (total-cost) (road-length ?a ?b))``).  Requirements are
declarations: a construct ocplan does not support (numeric fluents that
change, durative actions, preferences ...) is refused where it is used, with
an ``UnsupportedFeature`` naming it and where it is.  Every error
message starts with ``FILE:LINE:COL`` and says which section it was found in.
"""
from __future__ import annotations

import os
from collections.abc import Callable, Iterable

from ocplan.errors import (
    InputError,
    PDDLSemanticError,
    PDDLSyntaxError,
    Span,
    UnsupportedFeature,
)
from ocplan.files import read_text
from ocplan.pddl import ast
from ocplan.pddl.sexpr import SExpr, SList, Token, read

SUPPORTED_REQUIREMENTS = frozenset({
    ":strips", ":typing", ":negative-preconditions", ":equality", ":action-costs",
    ":disjunctive-preconditions", ":existential-preconditions", ":universal-preconditions",
    ":quantified-preconditions", ":conditional-effects", ":adl", ":derived-predicates",
})
# Requirements whose constructs ocplan refuses where a file uses them (the
# declaration alone is fine: generators declare more than they use).
KNOWN_REQUIREMENTS = SUPPORTED_REQUIREMENTS | frozenset({
    ":fluents", ":numeric-fluents", ":object-fluents", ":durative-actions",
    ":duration-inequalities", ":continuous-effects", ":timed-initial-literals",
    ":preferences", ":constraints", ":probabilistic-effects", ":non-deterministic",
    ":universal-effects", ":time", ":rewards",
})
_NUMERIC = frozenset({"<", ">", "<=", ">=", "increase", "decrease", "assign",
                      "scale-up", "scale-down"})
_QUANTIFIERS = frozenset({"exists", "forall"})


# --------------------------------------------------------------------------- helpers

def _syntax(msg: str, node: SExpr | None, fallback: Span | None = None) -> PDDLSyntaxError:
    return PDDLSyntaxError(msg, node.span if node is not None else fallback)


def _name(node: SExpr, what: str, context: str) -> str:
    if not isinstance(node, Token) or node.text.startswith(("?", ":")):
        raise _syntax(f"{context}: expected {what}, got {_show(node)}", node)
    return node.text


def _show(node: SExpr) -> str:
    text = repr(node)
    return repr(text if len(text) <= 40 else text[:37] + "...")


def _head(node: SExpr) -> str | None:
    if isinstance(node, SList) and node.items and isinstance(node.items[0], Token):
        return node.items[0].text
    return None


def _typed_list(items: tuple[SExpr, ...], context: str, variables: bool,
                span: Span) -> list[ast.Parameter]:
    """``a b - t c - (either u v) d`` -> Parameters; untyped names are ``object``."""
    out: list[ast.Parameter] = []
    pending: list[Token] = []
    i = 0
    while i < len(items):
        node = items[i]
        if isinstance(node, Token) and node.text == "-":
            if i + 1 >= len(items):
                raise _syntax(f"{context}: '-' must be followed by a type", node)
            if not pending:
                raise _syntax(f"{context}: '-' with no names before it", node)
            types = _type_spec(items[i + 1], context)
            out.extend(ast.Parameter(t.text.lstrip("?"), types, t.span) for t in pending)
            pending = []
            i += 2
            continue
        if not isinstance(node, Token):
            raise _syntax(f"{context}: expected a {'variable' if variables else 'name'}, "
                          f"got {_show(node)}", node)
        if variables and not node.text.startswith("?"):
            raise _syntax(f"{context}: expected a variable (?name), got {node.text!r}", node)
        if not variables and node.text.startswith(("?", ":")):
            raise _syntax(f"{context}: expected a name, got {node.text!r}", node)
        if variables and len(node.text) == 1:
            raise _syntax(f"{context}: '?' must be followed by a name", node)
        pending.append(node)
        i += 1
    out.extend(ast.Parameter(t.text.lstrip("?"), ("object",), t.span) for t in pending)
    return out


def _type_spec(node: SExpr, context: str) -> tuple[str, ...]:
    if isinstance(node, Token):
        return (_name(node, "a type name", context),)
    if _head(node) == "either" and len(node) >= 2:
        return tuple(_name(t, "a type name", context) for t in node.items[1:])
    raise _syntax(f"{context}: expected a type or (either TYPE ...), got {_show(node)}", node)


def _sections(root: SList, kind: str, source: str) -> tuple[str, Span, list[SList]]:
    """Check ``(define (KIND name) (:section ...) ...)`` and return name and sections."""
    if _head(root) != "define":
        raise _syntax(f"expected (define ({kind} NAME) ...), got {_show(root)}", root)
    if len(root) < 2 or _head(root[1]) != kind or len(root[1]) != 2:
        raise _syntax(f"expected ({kind} NAME) after 'define'",
                      root[1] if len(root) > 1 else root)
    name = _name(root[1][1], f"a {kind} name", f"({kind} ...)")
    sections = []
    for node in root.items[2:]:
        head = _head(node)
        if head is None or not head.startswith(":"):
            raise _syntax(f"in {kind} {name!r}: expected a section such as (:requirements ...), "
                          f"got {_show(node)}", node)
        sections.append(node)
    return name, root.span, sections


def _one_definition(text: str, source: str) -> SList:
    nodes = read(text, source)
    if not nodes:
        raise PDDLSyntaxError("the file is empty (expected (define ...))", Span(source, 1, 1))
    if len(nodes) > 1:
        raise _syntax("unexpected text after the end of the definition", nodes[1])
    if not isinstance(nodes[0], SList):
        raise _syntax("expected (define ...)", nodes[0])
    return nodes[0]


def _requirements(node: SList, context: str, warnings: list[str]) -> tuple[str, ...]:
    """The declared requirements.  They are declarations only: a construct is
    refused where it is used, and an unknown keyword is a warning."""
    reqs = []
    for tok in node.items[1:]:
        if not isinstance(tok, Token) or not tok.text.startswith(":"):
            raise _syntax(f"{context}: expected a requirement such as :strips, got {_show(tok)}", tok)
        if tok.text not in KNOWN_REQUIREMENTS:
            warnings.append(f"{tok.span}: warning: {context}: unknown requirement "
                            f"{_shorten(tok.text)} (ignored)")
        reqs.append(tok.text)
    return tuple(reqs)


def _shorten(text: str, limit: int = 60) -> str:
    return text if len(text) <= limit else text[:limit - 3] + "..."


class _Scope:
    """What a condition or effect may refer to: declared predicates, typed names."""

    def __init__(self, predicates: dict[str, ast.PredicateDef], objects: dict[str, tuple[str, ...]],
                 variables: dict[str, tuple[str, ...]], supertypes: dict[str, tuple[str, ...]],
                 lenient: bool = False):
        self.lenient = lenient  # no domain to check against (parse_problem without one)
        self.predicates = predicates
        self.objects = objects
        self.variables = variables
        self.supertypes = supertypes
        self._compatible: dict[tuple, bool] = {}  # (have, want) -> compatible; a problem's
        # init asks the same few questions tens of thousands of times

    def compatible(self, have: tuple[str, ...], want: tuple[str, ...]) -> bool:
        """Could an argument of type ``have`` ever be an instance of ``want``?"""
        known = self._compatible.get((have, want))
        if known is None:
            sup = self.supertypes
            known = self._compatible[have, want] = any(
                w in sup.get(h, (h, "object")) or h in sup.get(w, (w, "object"))
                for h in have for w in want)
        return known

    def term(self, tok: SExpr, context: str) -> tuple[ast.Term, tuple[str, ...]]:
        if not isinstance(tok, Token):
            raise _syntax(f"{context}: expected a variable or an object, got {_show(tok)}", tok)
        if tok.text.startswith("?"):
            name = tok.text[1:]
            if name not in self.variables:
                raise PDDLSemanticError(f"{context}: undeclared variable {tok.text}", tok.span)
            return ast.Variable(name, tok.span), self.variables[name]
        if tok.text.startswith(":"):
            raise _syntax(f"{context}: expected a variable or an object, got {tok.text!r}", tok)
        if tok.text not in self.objects:
            if self.lenient:
                return ast.Constant(tok.text, tok.span), ("object",)
            raise PDDLSemanticError(f"{context}: undeclared object or constant {tok.text!r}", tok.span)
        return ast.Constant(tok.text, tok.span), self.objects[tok.text]

    def atom(self, node: SList, context: str) -> ast.Atom:
        pred = node.items[0].text
        args = node.items[1:]
        if pred == "=":
            if len(args) != 2:
                raise PDDLSemanticError(f"{context}: '=' takes 2 arguments, got {len(args)}", node.span)
            terms = tuple(self.term(a, context)[0] for a in args)
            return ast.Atom("=", terms, node.span)
        decl = self.predicates.get(pred)
        if decl is None and self.lenient:
            return ast.Atom(pred, tuple(self.term(a, context)[0] for a in args), node.span)
        if decl is None:
            raise PDDLSemanticError(f"{context}: undeclared predicate {pred!r}", node.span)
        if len(args) != len(decl.params):
            raise PDDLSemanticError(
                f"{context}: predicate {pred!r} takes {len(decl.params)} argument(s), got {len(args)}",
                node.span)
        terms = []
        for tok, param in zip(args, decl.params):
            term, types = self.term(tok, context)
            if not self.compatible(types, param.types):
                raise PDDLSemanticError(
                    f"{context}: type mismatch: {tok.text!r} is of type {'/'.join(types)} but "
                    f"argument {param.name!r} of {pred!r} expects {'/'.join(param.types)}", tok.span)
            terms.append(term)
        return ast.Atom(pred, tuple(terms), node.span)

    def init_fact(self, node: SExpr, derived: set[str]) -> tuple[ast.Atom, tuple] | None:
        """An init fact written the usual way, ``(pred obj ...)`` with a declared,
        non-derived predicate over declared objects of fitting types, checked
        in one pass (problem files hold tens of thousands): the atom and its
        key ``(pred, obj, ...)``.  None for anything else, which ``literal``
        then reads with its messages."""
        if self.lenient or not isinstance(node, SList):
            return None
        items = node.items
        if not items or not isinstance(items[0], Token):
            return None
        pred = items[0].text
        decl = self.predicates.get(pred)
        if (decl is None or len(items) - 1 != len(decl.params) or pred in derived
                or pred in _NUMERIC or pred in _CONNECTIVES or pred == "when"):
            return None
        objects, compatible = self.objects, self.compatible
        terms = []
        key = [pred]
        for tok, param in zip(items[1:], decl.params):
            if not isinstance(tok, Token):
                return None
            name = tok.text
            types = objects.get(name)
            if types is None or not compatible(types, param.types):
                return None
            terms.append(ast.Constant(name, tok.span))
            key.append(name)
        return ast.Atom(pred, tuple(terms), node.span), tuple(key)

    def literal(self, node: SExpr, context: str) -> ast.Atom | ast.Not:
        """``(pred ...)`` or ``(not (pred ...))``: an effect or an init fact."""
        head = _head(node)
        if head is None:
            raise _syntax(f"{context}: expected a literal such as (pred ...) or (not (pred ...)), "
                          f"got {_show(node)}", node)
        if head == "not":
            if len(node) != 2 or _head(node[1]) in (None, "not", "and"):
                raise _syntax(f"{context}: expected (not (pred ...))", node)
            self._refuse(node[1], context)
            return ast.Not(self.atom(node[1], context), node.span)
        self._refuse(node, context)
        return self.atom(node, context)

    def condition(self, node: SExpr, context: str) -> ast.Condition:
        """Any goal description: and, or, not, imply, exists, forall, atoms, =."""
        if isinstance(node, SList) and not node.items:
            return ast.And((), node.span)
        head = _head(node)
        if head is None:
            raise _syntax(f"{context}: expected a condition such as (pred ...) or (and ...), "
                          f"got {_show(node)}", node)
        if head == "and":
            return ast.And(tuple(self.condition(p, context) for p in node.items[1:]), node.span)
        if head == "or":
            return ast.Or(tuple(self.condition(p, context) for p in node.items[1:]), node.span)
        if head == "not":
            if len(node) != 2:
                raise _syntax(f"{context}: (not ...) takes one condition", node)
            inner = node[1]
            if _head(inner) in _CONNECTIVES:
                return ast.Negation(self.condition(inner, context), node.span)
            return ast.Not(self.atom_condition(inner, context), node.span)
        if head == "imply":
            if len(node) != 3:
                raise _syntax(f"{context}: (imply A B) takes two conditions", node)
            return ast.Imply(self.condition(node[1], context), self.condition(node[2], context),
                             node.span)
        if head in _QUANTIFIERS:
            inner, params = self.quantified(node, context)
            body = inner.condition(node[2], context)
            cls = ast.Exists if head == "exists" else ast.ForAll
            return cls(params, body, node.span)
        return self.atom_condition(node, context)

    def atom_condition(self, node: SExpr, context: str) -> ast.Atom:
        if not isinstance(node, SList) or not node.items or not isinstance(node.items[0], Token):
            raise _syntax(f"{context}: expected a condition such as (pred ...), got {_show(node)}",
                          node)
        self._refuse(node, context)
        return self.atom(node, context)

    def quantified(self, node: SList, context: str) -> tuple["_Scope", tuple[ast.Parameter, ...]]:
        """The scope inside ``(exists|forall (?x - t ...) BODY)`` and its variables."""
        head = node.items[0].text
        if len(node) != 3 or not isinstance(node[1], SList):
            raise _syntax(f"{context}: expected ({head} (?x - type ...) BODY)", node)
        params = _typed_list(node[1].items, f"{context}, ({head} ...)", True, node[1].span)
        for p in params:
            for t in p.types:
                if not self.lenient and t not in self.supertypes:
                    raise PDDLSemanticError(f"{context}, ({head} ...): undeclared type {t!r}",
                                            p.span)
        names = [p.name for p in params]
        for p in params:
            if names.count(p.name) > 1:
                raise PDDLSemanticError(f"{context}, ({head} ...): ?{p.name} is declared twice",
                                        p.span)
        variables = dict(self.variables)
        variables.update((p.name, p.types) for p in params)
        inner = _Scope(self.predicates, self.objects, variables, self.supertypes, self.lenient)
        inner._compatible = self._compatible  # the same types
        return inner, tuple(params)

    def _refuse(self, node: SList, context: str) -> None:
        head = _head(node)
        if head in _NUMERIC:
            raise UnsupportedFeature(f"{context}: numeric expression ({head} ...) needs "
                                     f":numeric-fluents, which ocplan does not support "
                                     f"(only action costs)", node.span)
        if head in _UNSUPPORTED_HEADS and head not in self.predicates and (
                head != "at" or _is_time(node)):
            raise UnsupportedFeature(f"{context}: ({head} ...) is not supported "
                                     f"({_UNSUPPORTED_HEADS[head]})", node.span)
        if head in _CONNECTIVES or head == "when":
            raise _syntax(f"{context}: ({head} ...) is not allowed here", node)


def _is_time(node: SList) -> bool:
    """``(at 10 ...)`` or ``(at start ...)``, not the atom ``(at ?x ?y)``."""
    if len(node) < 2 or not isinstance(node[1], Token):
        return False
    word = node[1].text
    return word in ("start", "end") or word.replace(".", "", 1).isdigit()


_CONNECTIVES = frozenset({"and", "or", "not", "imply", "exists", "forall"})
_UNSUPPORTED_HEADS = {
    "preference": ":preferences", "probabilistic": "probabilistic effects",
    "oneof": "non-deterministic effects", "at": "timed initial literals or durative actions",
    "over": "durative actions",
}


# --------------------------------------------------------------------------- domain

def parse_domain(text: str, source: str = "<string>") -> ast.Domain:
    """Parse the text of a PDDL domain file."""
    root = _one_definition(text, source)
    name, span, sections = _sections(root, "domain", source)
    ctx = f"in domain {name!r}"
    d = _read_domain_sections(sections, ctx)
    type_names = _complete_types(d.types, ctx)
    supertypes = ast.Domain(name, d.requirements, tuple(d.types)).supertypes()
    check_types = _type_checker(type_names)
    _check_declared_types(d, ctx, check_types)
    objects = _constant_types(d.constants, ctx)
    axioms = [_derived(node, ctx, d.predicates, objects, supertypes, check_types)
              for node in d.derived_nodes]
    schemas = _schemas(d, ctx, objects, supertypes, check_types, {a.predicate for a in axioms})
    unique_constants = tuple({c.name: c for c in d.constants}.values())
    return ast.Domain(name, d.requirements, tuple(d.types), unique_constants,
                      tuple(d.predicates.values()), tuple(schemas), d.uses_costs,
                      tuple(d.functions.values()), tuple(axioms), span, tuple(d.warnings))


class _DomainSections:
    """What the sections of a domain declare; actions and rules still unread.
    (A plain class: a dataclass costs start-up time on every solve.)"""

    def __init__(self) -> None:
        self.requirements: tuple[str, ...] = ()
        self.warnings: list[str] = []
        self.types: list[ast.TypeDef] = []
        self.constants: list[ast.Parameter] = []
        self.predicates: dict[str, ast.PredicateDef] = {}
        self.uses_costs = False
        self.functions: dict[str, ast.PredicateDef] = {}
        self.action_nodes: list[SList] = []
        self.derived_nodes: list[SList] = []


def _read_domain_sections(sections: list[SList], ctx: str) -> _DomainSections:
    """Read the declaration sections; each but :action and :derived at most once."""
    d = _DomainSections()
    seen: dict[str, SList] = {}
    for sec in sections:
        head = sec[0].text
        if head not in (":action", ":derived") and head in seen:
            raise _syntax(f"{ctx}: section {head} appears twice", sec)
        seen[head] = sec
        if head == ":requirements":
            d.requirements = _requirements(sec, f"{ctx}, :requirements", d.warnings)
        elif head == ":types":
            _read_types(sec, ctx, d.types)
        elif head == ":constants":
            d.constants = _typed_list(sec.items[1:], f"{ctx}, :constants", False, sec.span)
        elif head == ":predicates":
            _read_predicates(sec, ctx, d.predicates)
        elif head == ":functions":
            d.uses_costs, d.functions = _functions(sec, f"{ctx}, :functions")
        elif head == ":action":
            d.action_nodes.append(sec)
        elif head == ":derived":
            d.derived_nodes.append(sec)
        elif head in (":durative-action", ":process", ":event", ":constraints"):
            raise UnsupportedFeature(f"{ctx}: {head} is not supported", sec.span)
        else:
            raise _syntax(f"{ctx}: unknown section {head}", sec)
    return d


def _read_types(sec: SList, ctx: str, types: list[ast.TypeDef]) -> None:
    """(:types ...) into ``types``: one parent per type; a later parent may refine object."""
    for p in _typed_list(sec.items[1:], f"{ctx}, :types", False, sec.span):
        if len(p.types) != 1:
            raise UnsupportedFeature(f"{ctx}, :types: (either ...) as a parent type is "
                                     f"not supported", p.span)
        if p.name == "object":
            continue
        old = next((t for t in types if t.name == p.name), None)
        if old is None:
            types.append(ast.TypeDef(p.name, p.types[0], p.span))
        elif old.parent == "object":  # e.g. "area - object" then "area - surface"
            types[types.index(old)] = ast.TypeDef(p.name, p.types[0], old.span)
        elif p.types[0] not in ("object", old.parent):
            raise PDDLSemanticError(f"{ctx}, :types: type {p.name!r} is declared with two "
                                    f"parents, {old.parent!r} and {p.types[0]!r}", p.span)


def _read_predicates(sec: SList, ctx: str, predicates: dict[str, ast.PredicateDef]) -> None:
    """(:predicates (NAME ?arg ...) ...) into ``predicates``, each name once."""
    for node in sec.items[1:]:
        pctx = f"{ctx}, :predicates"
        if not isinstance(node, SList) or not node.items:
            raise _syntax(f"{pctx}: expected (NAME ?arg ...), got {_show(node)}", node)
        pname = _name(node[0], "a predicate name", pctx)
        if pname in predicates:
            raise PDDLSemanticError(f"{pctx}: predicate {pname!r} is declared twice", node.span)
        params = _typed_list(node.items[1:], f"{pctx}, ({pname} ...)", True, node.span)
        predicates[pname] = ast.PredicateDef(pname, tuple(params), node.span)


def _complete_types(types: list[ast.TypeDef], ctx: str) -> set[str]:
    """Declare the parents that are only mentioned (under object), refuse cycles; the type names."""
    declared = {t.name for t in types}
    for t in list(types):
        if t.parent != "object" and t.parent not in declared:
            types.append(ast.TypeDef(t.parent, "object", t.span))
            declared.add(t.parent)
    _check_type_cycles(types, ctx)
    return declared | {"object"}


def _type_checker(type_names: set[str]) -> Callable[[Iterable[ast.Parameter], str], None]:
    """A check that every type of some parameters is declared."""
    def check_types(params: Iterable[ast.Parameter], where: str) -> None:
        for p in params:
            for t in p.types:
                if t not in type_names:
                    raise PDDLSemanticError(f"{where}: undeclared type {t!r}", p.span)
    return check_types


def _check_declared_types(d: _DomainSections, ctx: str, check_types) -> None:
    """The constants', predicates' and functions' types are declared."""
    check_types(d.constants, f"{ctx}, :constants")
    for pd in (*d.predicates.values(), *d.functions.values()):
        check_types(pd.params, f"{ctx}, {'function' if pd.name in d.functions else 'predicate'} "
                               f"{pd.name!r}")


def _constant_types(constants: list[ast.Parameter], ctx: str) -> dict[str, tuple[str, ...]]:
    """Constant -> its types; a constant declared twice must have the same types."""
    objects: dict[str, tuple[str, ...]] = {}
    for c in constants:
        if c.name in objects and objects[c.name] != c.types:
            raise PDDLSemanticError(f"{ctx}, :constants: {c.name!r} is declared twice with "
                                    f"different types", c.span)
        objects[c.name] = c.types
    return objects


def _schemas(d: _DomainSections, ctx: str, objects: dict[str, tuple[str, ...]], supertypes: dict,
             check_types, derived: set[str]) -> list[ast.Schema]:
    """Read the actions: names unique, no derived predicate in an effect."""
    schemas: list[ast.Schema] = []
    for node in d.action_nodes:
        schema = _action(node, ctx, d.predicates, objects, supertypes, d.uses_costs, d.functions,
                         check_types)
        if any(s.name == schema.name for s in schemas):
            raise PDDLSemanticError(f"{ctx}: action {schema.name!r} is defined twice", node.span)
        for atom in _effect_atoms(schema):
            if atom.predicate in derived:
                raise PDDLSemanticError(f"{ctx}, action {schema.name!r}: derived predicate "
                                        f"{atom.predicate!r} cannot be an effect", atom.span)
        schemas.append(schema)
    return schemas


def _effect_atoms(schema: ast.Schema):
    yield from schema.add
    yield from schema.delete
    for e in schema.effects:
        yield from e.add
        yield from e.delete


def _derived(node: SList, ctx: str, predicates: dict, objects: dict, supertypes: dict,
             check_types) -> ast.Axiom:
    """``(:derived (pred ?x - t ...) BODY)``.  A derived predicate missing from
    :predicates is declared by its rule's head."""
    if len(node) != 3 or not isinstance(node[1], SList) or not node[1].items:
        raise _syntax(f"{ctx}: expected (:derived (PREDICATE ?x ...) CONDITION)", node)
    pname = _name(node[1][0], "a predicate name", f"{ctx}, :derived")
    dctx = f"{ctx}, (:derived ({pname} ...))"
    params = _typed_list(node[1].items[1:], dctx, True, node[1].span)
    check_types(params, dctx)
    names = [p.name for p in params]
    for p in params:
        if names.count(p.name) > 1:
            raise PDDLSemanticError(f"{dctx}: ?{p.name} is declared twice", p.span)
    decl = predicates.get(pname)
    if decl is None:
        predicates[pname] = ast.PredicateDef(pname, tuple(params), node[1].span)
    elif len(decl.params) != len(params):
        raise PDDLSemanticError(f"{dctx}: predicate {pname!r} takes {len(decl.params)} "
                                f"argument(s), the rule's head has {len(params)}", node[1].span)
    elif any(p.types == ("object",) for p in params):
        # An untyped head takes the declared types (psr and others write it so).
        params = [p.replace(types=d.types) if p.types == ("object",) else p
                  for p, d in zip(params, decl.params)]
    scope = _Scope(predicates, objects, {p.name: p.types for p in params}, supertypes)
    body = scope.condition(node[2], dctx)
    return ast.Axiom(pname, tuple(params), body, node.span)


def _check_type_cycles(types: list[ast.TypeDef], ctx: str) -> None:
    parent = {t.name: t for t in types}
    for t in types:
        seen = {t.name}
        cur = t.parent
        while cur in parent:
            if cur in seen:
                raise PDDLSemanticError(f"{ctx}, :types: type {t.name!r} is its own ancestor", t.span)
            seen.add(cur)
            cur = parent[cur].parent


def _functions(sec: SList, ctx: str) -> tuple[bool, dict[str, ast.PredicateDef]]:
    """(whether ``(total-cost)`` is declared, the other numeric functions)."""
    items = list(sec.items[1:])
    uses_costs = False
    functions: dict[str, ast.PredicateDef] = {}
    i = 0
    while i < len(items):
        node = items[i]
        if isinstance(node, Token) and node.text == "-":
            if i + 1 >= len(items) or not isinstance(items[i + 1], Token) or items[i + 1].text != "number":
                raise UnsupportedFeature(f"{ctx}: only functions of type number are supported "
                                         f"(object fluents are not)", node.span)
            i += 2
            continue
        if not isinstance(node, SList) or not node.items:
            raise _syntax(f"{ctx}: expected (NAME ?arg ...), got {_show(node)}", node)
        fname = _name(node[0], "a function name", ctx)
        if fname == "total-cost" and len(node) == 1:
            uses_costs = True
        else:
            if fname in functions:
                raise PDDLSemanticError(f"{ctx}: function {fname!r} is declared twice", node.span)
            params = _typed_list(node.items[1:], f"{ctx}, ({fname} ...)", True, node.span)
            functions[fname] = ast.PredicateDef(fname, tuple(params), node.span)
        i += 1
    return uses_costs, functions


def _action(node: SList, ctx: str, predicates, objects, supertypes, uses_costs, functions,
            check_types) -> ast.Schema:
    if len(node) < 2:
        raise _syntax(f"{ctx}: expected (:action NAME :parameters (...) ...)", node)
    name = _name(node[1], "an action name", f"{ctx}, :action")
    actx = f"in action {name!r}"
    fields: dict[str, SExpr] = {}
    rest = node.items[2:]
    if len(rest) % 2:
        raise _syntax(f"{actx}: expected pairs of :keyword VALUE", rest[-1])
    for key, value in zip(rest[::2], rest[1::2]):
        if not isinstance(key, Token) or key.text not in (":parameters", ":precondition", ":effect"):
            raise _syntax(f"{actx}: expected :parameters, :precondition or :effect, got {_show(key)}", key)
        if key.text in fields:
            raise _syntax(f"{actx}: {key.text} appears twice", key)
        fields[key.text] = value
    params: list[ast.Parameter] = []
    if ":parameters" in fields:
        pnode = fields[":parameters"]
        if not isinstance(pnode, SList):
            raise _syntax(f"{actx}, :parameters: expected a list (?x - type ...)", pnode)
        params = _typed_list(pnode.items, f"{actx}, :parameters", True, pnode.span)
        check_types(params, f"{actx}, :parameters")
        names = [p.name for p in params]
        for p in params:
            if names.count(p.name) > 1:
                raise PDDLSemanticError(f"{actx}, :parameters: ?{p.name} is declared twice", p.span)
    scope = _Scope(predicates, objects, {p.name: p.types for p in params}, supertypes)
    pre: ast.Condition = ast.And(())
    if ":precondition" in fields:
        pre = scope.condition(fields[":precondition"], f"{actx}, :precondition")
    reader = _EffectReader(scope, f"{actx}, :effect", uses_costs, functions)
    if ":effect" in fields:
        reader.read(fields[":effect"], scope, (), ())
    cost = reader.cost if reader.cost is not None else (1 if not uses_costs else 0)
    return ast.Schema(name, tuple(params), pre, tuple(reader.add), tuple(reader.delete), cost,
                      reader.conditional(), reader.cost_function, node.span)


class _EffectReader:
    """Reads an effect tree into unconditional adds and deletes, conditional
    effects grouped by (universal variables, condition), and the cost."""

    def __init__(self, scope: _Scope, ctx: str, uses_costs: bool, functions: dict):
        self.ctx = ctx
        self.uses_costs = uses_costs
        self.functions = functions
        self.add: list[ast.Atom] = []
        self.delete: list[ast.Atom] = []
        self.groups: dict[tuple, tuple[list, list, object]] = {}
        self.cost: int | None = None
        self.cost_function: ast.Atom | None = None

    def read(self, node: SExpr, scope: _Scope, params: tuple, conditions: tuple) -> None:
        ctx = self.ctx
        if isinstance(node, SList) and not node.items:
            return
        head = _head(node)
        if head == "and":
            for part in node.items[1:]:
                self.read(part, scope, params, conditions)
        elif head == "forall":
            inner, new = scope.quantified(node, ctx)
            self.read(node[2], inner, params + new, conditions)
        elif head == "when":
            if len(node) != 3:
                raise _syntax(f"{ctx}: expected (when CONDITION EFFECT)", node)
            cond = scope.condition(node[1], f"{ctx}, (when ...)")
            self.read(node[2], scope, params, conditions + (cond,))
        elif head == "increase":
            if params or conditions:
                raise UnsupportedFeature(f"{ctx}: a cost inside (forall ...) or (when ...) is "
                                         f"not supported", node.span)
            if self.cost is not None:
                raise PDDLSemanticError(f"{ctx}: total-cost is increased twice", node.span)
            self.cost, self.cost_function = _cost(node, ctx, self.uses_costs, self.functions,
                                                  scope)
        elif head in _NUMERIC:
            raise UnsupportedFeature(f"{ctx}: ({head} ...) changes a numeric fluent; ocplan "
                                     f"supports only (increase (total-cost) ...)", node.span)
        else:
            lit = scope.literal(node, ctx)
            atom = lit.atom if isinstance(lit, ast.Not) else lit
            if atom.predicate == "=":
                raise PDDLSemanticError(f"{ctx}: '=' cannot be an effect", node.span)
            if not params and not conditions:
                (self.delete if isinstance(lit, ast.Not) else self.add).append(atom)
                return
            key = (params, conditions)
            group = self.groups.get(key)
            if group is None:
                group = self.groups[key] = ([], [], node.span)
            group[1 if isinstance(lit, ast.Not) else 0].append(atom)

    def conditional(self) -> tuple[ast.ConditionalEffect, ...]:
        out = []
        for (params, conditions), (add, delete, span) in self.groups.items():
            cond = conditions[0] if len(conditions) == 1 else ast.And(conditions)
            out.append(ast.ConditionalEffect(params, cond, tuple(add), tuple(delete), span))
        return tuple(out)


def _cost(node: SList, ctx: str, uses_costs: bool, functions: dict,
          scope: _Scope) -> tuple[int, ast.Atom | None]:
    """``(increase (total-cost) N)`` -> (N, None); ``(increase (total-cost)
    (f ?x ...))`` -> (0, the term), f a static function of the problem."""
    if len(node) != 3 or _head(node[1]) is None:
        raise _syntax(f"{ctx}: expected (increase (total-cost) AMOUNT)", node)
    if _head(node[1]) != "total-cost" or len(node[1]) != 1:
        if _head(node[1]) in functions:
            raise UnsupportedFeature(f"{ctx}: (increase ({_head(node[1])} ...) ...) changes a "
                                     f"numeric fluent; ocplan supports only (increase "
                                     f"(total-cost) ...)", node.span)
        raise PDDLSemanticError(f"{ctx}: {_show(node[1])} is not a declared function "
                                f"(expected (total-cost))", node[1].span)
    if not uses_costs:
        raise PDDLSemanticError(f"{ctx}: (total-cost) is not declared in :functions", node.span)
    amount = node[2]
    if isinstance(amount, SList):
        fname = _head(amount)
        if fname is None or fname not in functions:
            raise PDDLSemanticError(f"{ctx}: the cost {_show(amount)} is not a number nor a "
                                    f"declared function", amount.span)
        decl = functions[fname]
        args = amount.items[1:]
        if len(args) != len(decl.params):
            raise PDDLSemanticError(f"{ctx}: function {fname!r} takes {len(decl.params)} "
                                    f"argument(s), got {len(args)}", amount.span)
        terms = []
        for tok, param in zip(args, decl.params):
            term, types = scope.term(tok, ctx)
            if not scope.compatible(types, param.types):
                raise PDDLSemanticError(f"{ctx}: type mismatch: {tok.text!r} is of type "
                                        f"{'/'.join(types)} but argument {param.name!r} of "
                                        f"{fname!r} expects {'/'.join(param.types)}", tok.span)
            terms.append(term)
        return 0, ast.Atom(fname, tuple(terms), amount.span)
    try:
        value = float(amount.text)
    except ValueError:
        raise _syntax(f"{ctx}: expected a number, got {amount.text!r}", amount) from None
    if value < 0 or value != int(value):
        raise UnsupportedFeature(f"{ctx}: action costs must be non-negative integers, got "
                                 f"{amount.text}", amount.span)
    return int(value), None


# --------------------------------------------------------------------------- problem

def parse_problem(text: str, source: str = "<string>",
                  domain: ast.Domain | None = None) -> ast.Problem:
    """Parse a problem file.  With ``domain``, names and types are checked
    against it (``ocplan`` always passes the domain; the AST is the same)."""
    root = _one_definition(text, source)
    name, span, sections = _sections(root, "problem", source)
    ctx = f"in problem {name!r}"
    dom_name = None
    dom_span = None
    requirements: tuple[str, ...] = ()
    warnings: list[str] = []
    objects: list[ast.Parameter] = []
    init_nodes: list[SExpr] = []
    goal_node: SExpr | None = None
    metric = None
    seen = set()
    for sec in sections:
        head = sec[0].text
        if head in seen:
            raise _syntax(f"{ctx}: section {head} appears twice", sec)
        seen.add(head)
        if head == ":domain":
            if len(sec) != 2:
                raise _syntax(f"{ctx}: expected (:domain NAME)", sec)
            dom_name = _name(sec[1], "a domain name", f"{ctx}, :domain")
            dom_span = sec.span
        elif head == ":requirements":
            requirements = _requirements(sec, f"{ctx}, :requirements", warnings)
        elif head == ":objects":
            objects = _typed_list(sec.items[1:], f"{ctx}, :objects", False, sec.span)
        elif head == ":init":
            init_nodes = list(sec.items[1:])
        elif head == ":goal":
            if len(sec) != 2:
                raise _syntax(f"{ctx}: expected (:goal CONDITION)", sec)
            goal_node = sec[1]
        elif head == ":metric":
            metric = _metric(sec, ctx)
        elif head in (":constraints", ":length"):
            raise UnsupportedFeature(f"{ctx}: {head} is not supported", sec.span)
        else:
            raise _syntax(f"{ctx}: unknown section {head}", sec)
    if dom_name is None:
        raise PDDLSyntaxError(f"{ctx}: missing (:domain NAME)", span)
    if goal_node is None:
        raise PDDLSyntaxError(f"{ctx}: missing (:goal ...)", span)

    if domain is None:
        scope = _untyped_scope(objects, init_nodes, goal_node)
    else:
        scope = _problem_scope(domain, objects, ctx)
        if metric is not None and not domain.uses_costs:
            raise PDDLSemanticError(f"{ctx}, :metric: the domain declares no (total-cost) function",
                                    span)
    if domain is not None and dom_name != domain.name:
        warnings.append(f"{dom_span}: warning: {ctx}: the problem names domain "
                        f"{_shorten(dom_name)!r}, but the domain is {_shorten(domain.name)!r}")
    derived = {a.predicate for a in domain.axioms} if domain is not None else set()
    init: list[ast.Atom] = []
    values: dict[ast.Atom, ast.FunctionValue] = {}
    seen_atoms = set()  # (pred, obj, ...) of the facts so far
    for node in init_nodes:
        fast = scope.init_fact(node, derived)
        if fast is not None:
            lit, key = fast
        else:
            if _head(node) == "=":
                value = _init_function(node, ctx, domain, scope)
                if value is not None:
                    if value.term in values and values[value.term].value != value.value:
                        raise PDDLSemanticError(f"{ctx}, :init: {value.term} is given two "
                                                f"values", node.span)
                    values[value.term] = value
                continue
            lit = scope.literal(node, f"{ctx}, :init")
            if isinstance(lit, ast.Not):
                continue  # closed world: a negative initial literal says nothing new
            if lit.predicate == "=":
                raise PDDLSemanticError(f"{ctx}, :init: '=' is not a fact", node.span)
            if lit.predicate in derived:
                raise PDDLSemanticError(f"{ctx}, :init: {lit.predicate!r} is a derived "
                                        f"predicate; its rules decide where it holds", node.span)
            key = (lit.predicate, *(t.name for t in lit.args))
        if key not in seen_atoms:
            seen_atoms.add(key)
            init.append(lit)
    goal = scope.condition(goal_node, f"{ctx}, :goal")
    objs = tuple({o.name: o for o in objects}.values())
    return ast.Problem(name, dom_name, objs, tuple(init), goal, metric, requirements,
                       tuple(values.values()), span, tuple(warnings))


def _metric(sec: SList, ctx: str) -> str:
    if (len(sec) == 3 and isinstance(sec[1], Token) and sec[1].text == "minimize"
            and _head(sec[2]) == "total-cost" and len(sec[2]) == 1):
        return "minimize (total-cost)"
    raise UnsupportedFeature(f"{ctx}: only (:metric minimize (total-cost)) is supported", sec.span)


def _init_function(node: SList, ctx: str, domain: ast.Domain | None,
                   scope: _Scope) -> ast.FunctionValue | None:
    """``(= (total-cost) N)`` (None: costs start at 0 anyway) or ``(= (f a ...) N)``."""
    ictx = f"{ctx}, :init"
    if len(node) != 3 or _head(node[1]) is None or not isinstance(node[2], Token):
        raise _syntax(f"{ictx}: expected (= (FUNCTION object ...) NUMBER)", node)
    try:
        number = float(node[2].text)
    except ValueError:
        raise _syntax(f"{ictx}: expected a number, got {_show(node[2])}", node[2]) from None
    fname = _head(node[1])
    if fname == "total-cost" and len(node[1]) == 1:
        if domain is not None and not domain.uses_costs:
            raise PDDLSemanticError(f"{ictx}: the domain declares no (total-cost) function",
                                    node.span)
        return None
    decl = next((f for f in domain.functions if f.name == fname), None) if domain else None
    if domain is not None and decl is None:
        raise PDDLSemanticError(f"{ictx}: undeclared function {_shorten(fname)!r}", node[1].span)
    args = node[1].items[1:]
    if decl is not None and len(args) != len(decl.params):
        raise PDDLSemanticError(f"{ictx}: function {fname!r} takes {len(decl.params)} "
                                f"argument(s), got {len(args)}", node[1].span)
    terms = tuple(scope.term(a, ictx)[0] for a in args)
    value = int(number) if number == int(number) else number
    return ast.FunctionValue(ast.Atom(fname, terms, node[1].span), value, node.span)


def _problem_scope(domain: ast.Domain, objects: list[ast.Parameter], ctx: str) -> _Scope:
    supertypes = domain.supertypes()
    table: dict[str, tuple[str, ...]] = {c.name: c.types for c in domain.constants}
    for o in objects:
        for t in o.types:
            if t not in supertypes:
                raise PDDLSemanticError(f"{ctx}, :objects: undeclared type {t!r}", o.span)
        if len(o.types) != 1:
            raise PDDLSemanticError(f"{ctx}, :objects: an object needs one type, not (either ...)",
                                    o.span)
        if o.name in table and table[o.name] != o.types:
            raise PDDLSemanticError(f"{ctx}, :objects: {o.name!r} is declared twice with "
                                    f"different types", o.span)
        table[o.name] = o.types
    preds = {p.name: p for p in domain.predicates}
    return _Scope(preds, table, {}, supertypes)


def _untyped_scope(objects, init_nodes, goal_node) -> _Scope:
    """Without a domain the AST can still be built: any predicate, any name."""
    return _Scope({}, {o.name: o.types for o in objects}, {}, {}, lenient=True)


# --------------------------------------------------------------------------- files

def parse_domain_file(path: str | os.PathLike) -> ast.Domain:
    return parse_domain(read_text(path, "PDDL"), str(path))


def parse_problem_file(path: str | os.PathLike, domain: ast.Domain | None = None) -> ast.Problem:
    return parse_problem(read_text(path, "PDDL"), str(path), domain)


def read_domain_name(path: str | os.PathLike) -> str | None:
    """The ``(:domain NAME)`` of a problem file, or None if it cannot be read."""
    try:
        root = _one_definition(read_text(path, "PDDL"), str(path))
    except (InputError, PDDLSyntaxError):
        return None
    for node in root.items[2:]:
        if _head(node) == ":domain" and len(node) == 2 and isinstance(node[1], Token):
            return node[1].text
    return None
