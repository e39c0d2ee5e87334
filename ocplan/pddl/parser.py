"""s-expressions -> AST, with the semantic checks a user needs to hear about.

Supported fragment: :strips, :typing, :constants, :negative-preconditions,
:equality and :action-costs (``(increase (total-cost) N)`` with a constant N,
``(:metric minimize (total-cost))``).  Anything else is refused with an
``UnsupportedFeature`` naming the construct and where it is.  Every error
message starts with ``FILE:LINE:COL`` and says which section it was found in.
"""
from __future__ import annotations

import os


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
})
KNOWN_REQUIREMENTS = SUPPORTED_REQUIREMENTS | frozenset({
    ":disjunctive-preconditions", ":existential-preconditions", ":universal-preconditions",
    ":quantified-preconditions", ":conditional-effects", ":fluents", ":numeric-fluents",
    ":object-fluents", ":adl", ":durative-actions", ":duration-inequalities",
    ":continuous-effects", ":derived-predicates", ":timed-initial-literals",
    ":preferences", ":constraints",
})
_UNSUPPORTED_CONNECTIVES = {
    "or": ":disjunctive-preconditions", "imply": ":disjunctive-preconditions",
    "exists": ":existential-preconditions", "forall": ":universal-preconditions",
    "when": ":conditional-effects",
}
_NUMERIC = frozenset({"<", ">", "<=", ">=", "increase", "decrease", "assign",
                      "scale-up", "scale-down"})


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


def _requirements(node: SList, context: str) -> tuple[str, ...]:
    reqs = []
    for tok in node.items[1:]:
        if not isinstance(tok, Token) or not tok.text.startswith(":"):
            raise _syntax(f"{context}: expected a requirement such as :strips, got {_show(tok)}", tok)
        if tok.text not in KNOWN_REQUIREMENTS:
            raise _syntax(f"{context}: unknown requirement {tok.text}", tok)
        if tok.text not in SUPPORTED_REQUIREMENTS:
            raise UnsupportedFeature(
                f"requirement {tok.text} is not supported (ocplan supports "
                f"{' '.join(sorted(SUPPORTED_REQUIREMENTS))})", tok.span)
        reqs.append(tok.text)
    return tuple(reqs)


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

    def compatible(self, have: tuple[str, ...], want: tuple[str, ...]) -> bool:
        """Could an argument of type ``have`` ever be an instance of ``want``?"""
        for h in have:
            for w in want:
                if w in self.supertypes.get(h, (h, "object")) or h in self.supertypes.get(w, (w, "object")):
                    return True
        return False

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

    def literal(self, node: SExpr, context: str) -> ast.Atom | ast.Not:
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
        if isinstance(node, SList) and not node.items:
            return ast.And((), node.span)
        if _head(node) == "and":
            return ast.And(tuple(self.condition(p, context) for p in node.items[1:]), node.span)
        return self.literal(node, context)

    def _refuse(self, node: SList, context: str) -> None:
        head = _head(node)
        if head in _UNSUPPORTED_CONNECTIVES:
            raise UnsupportedFeature(
                f"{context}: ({head} ...) needs {_UNSUPPORTED_CONNECTIVES[head]}, "
                f"which ocplan does not support", node.span)
        if head in _NUMERIC:
            raise UnsupportedFeature(f"{context}: numeric expression ({head} ...) needs :fluents, "
                                     f"which ocplan does not support", node.span)


# --------------------------------------------------------------------------- domain

def parse_domain(text: str, source: str = "<string>") -> ast.Domain:
    """Parse the text of a PDDL domain file."""
    root = _one_definition(text, source)
    name, span, sections = _sections(root, "domain", source)
    ctx = f"in domain {name!r}"
    requirements: tuple[str, ...] = ()
    types: list[ast.TypeDef] = []
    constants: list[ast.Parameter] = []
    predicates: dict[str, ast.PredicateDef] = {}
    uses_costs = False
    action_nodes: list[SList] = []
    seen: dict[str, SList] = {}
    for sec in sections:
        head = sec[0].text
        if head != ":action" and head in seen:
            raise _syntax(f"{ctx}: section {head} appears twice", sec)
        seen[head] = sec
        if head == ":requirements":
            requirements = _requirements(sec, f"{ctx}, :requirements")
        elif head == ":types":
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
        elif head == ":constants":
            constants = _typed_list(sec.items[1:], f"{ctx}, :constants", False, sec.span)
        elif head == ":predicates":
            for node in sec.items[1:]:
                pctx = f"{ctx}, :predicates"
                if not isinstance(node, SList) or not node.items:
                    raise _syntax(f"{pctx}: expected (NAME ?arg ...), got {_show(node)}", node)
                pname = _name(node[0], "a predicate name", pctx)
                if pname in predicates:
                    raise PDDLSemanticError(f"{pctx}: predicate {pname!r} is declared twice", node.span)
                params = _typed_list(node.items[1:], f"{pctx}, ({pname} ...)", True, node.span)
                predicates[pname] = ast.PredicateDef(pname, tuple(params), node.span)
        elif head == ":functions":
            uses_costs = _functions(sec, f"{ctx}, :functions")
        elif head == ":action":
            action_nodes.append(sec)
        elif head in (":durative-action", ":derived", ":process", ":event", ":constraints"):
            raise UnsupportedFeature(f"{ctx}: {head} is not supported", sec.span)
        else:
            raise _syntax(f"{ctx}: unknown section {head}", sec)

    # Types: parents that are only mentioned are implicitly declared under object.
    declared = {t.name for t in types}
    for t in list(types):
        if t.parent != "object" and t.parent not in declared:
            types.append(ast.TypeDef(t.parent, "object", t.span))
            declared.add(t.parent)
    type_names = declared | {"object"}
    _check_type_cycles(types, ctx)
    partial = ast.Domain(name, requirements, tuple(types))
    supertypes = partial.supertypes()

    def check_types(params, where):
        for p in params:
            for t in p.types:
                if t not in type_names:
                    raise PDDLSemanticError(f"{where}: undeclared type {t!r}", p.span)

    check_types(constants, f"{ctx}, :constants")
    for pd in predicates.values():
        check_types(pd.params, f"{ctx}, predicate {pd.name!r}")
    objects: dict[str, tuple[str, ...]] = {}
    for c in constants:
        if c.name in objects and objects[c.name] != c.types:
            raise PDDLSemanticError(f"{ctx}, :constants: {c.name!r} is declared twice with "
                                    f"different types", c.span)
        objects[c.name] = c.types

    schemas: list[ast.Schema] = []
    for node in action_nodes:
        schema = _action(node, ctx, predicates, objects, supertypes, uses_costs, check_types)
        if any(s.name == schema.name for s in schemas):
            raise PDDLSemanticError(f"{ctx}: action {schema.name!r} is defined twice", node.span)
        schemas.append(schema)

    unique_constants = tuple({c.name: c for c in constants}.values())
    return ast.Domain(name, requirements, tuple(types), unique_constants,
                      tuple(predicates.values()), tuple(schemas), uses_costs, span)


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


def _functions(sec: SList, ctx: str) -> bool:
    items = list(sec.items[1:])
    uses_costs = False
    i = 0
    while i < len(items):
        node = items[i]
        if isinstance(node, Token) and node.text == "-":
            if i + 1 >= len(items) or not isinstance(items[i + 1], Token) or items[i + 1].text != "number":
                raise UnsupportedFeature(f"{ctx}: only functions of type number are supported",
                                         node.span)
            i += 2
            continue
        if _head(node) == "total-cost" and len(node) == 1:
            uses_costs = True
        else:
            raise UnsupportedFeature(
                f"{ctx}: function {_show(node)} needs :fluents; only (total-cost) is supported",
                node.span)
        i += 1
    return uses_costs


def _action(node: SList, ctx: str, predicates, objects, supertypes, uses_costs,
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
    add: list[ast.Atom] = []
    delete: list[ast.Atom] = []
    cost = 1 if not uses_costs else 0
    if ":effect" in fields:
        cost_seen = False
        for eff in _effect_parts(fields[":effect"], f"{actx}, :effect"):
            head = _head(eff)
            if head == "increase":
                if cost_seen:
                    raise PDDLSemanticError(f"{actx}, :effect: total-cost is increased twice", eff.span)
                cost = _cost(eff, actx, uses_costs)
                cost_seen = True
                continue
            lit = scope.literal(eff, f"{actx}, :effect")
            if isinstance(lit, ast.Atom) and lit.predicate == "=" or \
               isinstance(lit, ast.Not) and lit.atom.predicate == "=":
                raise PDDLSemanticError(f"{actx}, :effect: '=' cannot be an effect", eff.span)
            (delete.append(lit.atom) if isinstance(lit, ast.Not) else add.append(lit))
    return ast.Schema(name, tuple(params), pre, tuple(add), tuple(delete), cost, node.span)


def _effect_parts(node: SExpr, ctx: str) -> list[SExpr]:
    if isinstance(node, SList) and not node.items:
        return []
    if _head(node) == "and":
        out = []
        for part in node.items[1:]:
            out.extend(_effect_parts(part, ctx))
        return out
    if _head(node) == "forall":
        raise UnsupportedFeature(f"{ctx}: (forall ...) effects need :conditional-effects, "
                                 f"which ocplan does not support", node.span)
    return [node]


def _cost(node: SList, actx: str, uses_costs: bool) -> int:
    ctx = f"{actx}, :effect"
    if len(node) != 3 or _head(node[1]) != "total-cost" or len(node[1]) != 1:
        raise UnsupportedFeature(f"{ctx}: only (increase (total-cost) N) is supported", node.span)
    if not uses_costs:
        raise PDDLSemanticError(f"{ctx}: (total-cost) is not declared in :functions", node.span)
    amount = node[2]
    if isinstance(amount, SList):
        raise UnsupportedFeature(f"{ctx}: the cost must be a constant number; a function "
                                 f"value needs :numeric-fluents", amount.span)
    try:
        value = float(amount.text)
    except ValueError:
        raise _syntax(f"{ctx}: expected a number, got {amount.text!r}", amount) from None
    if value < 0 or value != int(value):
        raise UnsupportedFeature(f"{ctx}: action costs must be non-negative integers, got "
                                 f"{amount.text}", amount.span)
    return int(value)


# --------------------------------------------------------------------------- problem

def parse_problem(text: str, source: str = "<string>",
                  domain: ast.Domain | None = None) -> ast.Problem:
    """Parse a problem file.  With ``domain``, names and types are checked
    against it (``ocplan`` always passes the domain; the AST is the same)."""
    root = _one_definition(text, source)
    name, span, sections = _sections(root, "problem", source)
    ctx = f"in problem {name!r}"
    dom_name = None
    requirements: tuple[str, ...] = ()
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
        elif head == ":requirements":
            requirements = _requirements(sec, f"{ctx}, :requirements")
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
    init: list[ast.Atom] = []
    seen_atoms = set()
    for node in init_nodes:
        if _head(node) == "=":
            _init_function(node, ctx, domain)
            continue
        lit = scope.literal(node, f"{ctx}, :init")
        if isinstance(lit, ast.Not):
            continue  # closed world: a negative initial literal says nothing new
        if lit.predicate == "=":
            raise PDDLSemanticError(f"{ctx}, :init: '=' is not a fact", node.span)
        if lit not in seen_atoms:
            seen_atoms.add(lit)
            init.append(lit)
    goal = scope.condition(goal_node, f"{ctx}, :goal")
    objs = tuple({o.name: o for o in objects}.values())
    return ast.Problem(name, dom_name, objs, tuple(init), goal, metric, requirements, span)


def _metric(sec: SList, ctx: str) -> str:
    if (len(sec) == 3 and isinstance(sec[1], Token) and sec[1].text == "minimize"
            and _head(sec[2]) == "total-cost" and len(sec[2]) == 1):
        return "minimize (total-cost)"
    raise UnsupportedFeature(f"{ctx}: only (:metric minimize (total-cost)) is supported", sec.span)


def _init_function(node: SList, ctx: str, domain: ast.Domain | None) -> None:
    if (len(node) == 3 and _head(node[1]) == "total-cost" and len(node[1]) == 1
            and isinstance(node[2], Token)):
        try:
            float(node[2].text)
        except ValueError:
            raise _syntax(f"{ctx}, :init: expected a number, got {node[2].text!r}", node[2]) from None
        if domain is not None and not domain.uses_costs:
            raise PDDLSemanticError(f"{ctx}, :init: the domain declares no (total-cost) function",
                                    node.span)
        return
    raise UnsupportedFeature(f"{ctx}, :init: numeric fluent values are not supported "
                             f"(only (= (total-cost) N))", node.span)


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
