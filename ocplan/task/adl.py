"""Instantiation of ADL tasks: quantifiers, disjunction, conditional effects, axioms.

The STRIPS path (``ocplan.task.instantiate``) handles every task whose
conditions are conjunctions of literals; this module the rest, in stages:

1. **Normalise** (``ocplan.task.normalize``): every precondition, effect
   condition, rule body and the goal to NNF; existentials become parameters;
   small disjunctions split the action, effect or rule.
2. **Join**: each normalised piece becomes a ``LiftedAction`` of the
   relaxed-reachability fix point: an action (its literals), a conditional
   effect (the action's literals and the effect condition's, with the
   effect's variables as extra parameters), a rule (its body, adding its
   head).  The fix point treats rules as actions, so derived atoms are
   reached like any other.  Complex parts (``forall``, big ``or``) are
   ignored there: the join over-approximates, which is sound.
3. **Ground**: operators from the action bindings, each conditional effect
   attached to the operator whose binding it extends; complex parts are
   expanded (``ocplan.task.formulas``), auxiliary derived facts made for
   what is not a conjunction, and statics evaluated.  Rules become ground
   ``Axiom`` records in strata.

Derived predicates are stratified on the lifted level: a predicate used
negatively (in NNF) in a rule of another is in a strictly later stratum.
"""
from __future__ import annotations

from ocplan.errors import UnsupportedFeature
from ocplan.pddl.ast import And, Atom, Domain, Not, Problem, Schema, Variable
from ocplan.task.formulas import FALSE, FormulaGrounder
from ocplan.task.normalize import Fresh, atoms_with_polarity, nnf, split, substitute
from ocplan.task.reachability import explore
from ocplan.task.strips import Axiom, CondEffect, GroundTask, Operator

GOAL_FACT = ("ocplan:goal",)


class _Piece:
    """A normalised action, effect or rule: its join schema and what grounding needs."""

    __slots__ = ("kind", "owner", "schema", "conjunct", "visible", "source", "lifted")

    def __init__(self, kind, owner, schema, conjunct, visible, source):
        self.kind = kind            # "action", "effect" or "rule"
        self.owner = owner          # for an effect: index of its action piece
        self.schema = schema        # ast.Schema for _lift (a conjunction of literals)
        self.conjunct = conjunct    # the Conjunct (complex parts to ground)
        # An action's parameters shown in the plan (existentials come after);
        # an effect's leading parameters that are its action's (its operator key).
        self.visible = visible
        self.source = source        # the user's Schema or Axiom
        self.lifted = None


def normalise(domain: Domain) -> list[_Piece]:
    """Every action, conditional effect and rule of ``domain`` as join pieces."""
    pieces: list[_Piece] = []
    fresh = Fresh()
    for schema in domain.schemas:
        effects = []
        for e in schema.effects:
            params, mapping = fresh.rename(e.params)
            effects.append(e.replace(params=params, condition=substitute(e.condition, mapping),
                                     add=tuple(substitute(a, mapping) for a in e.add),
                                     delete=tuple(substitute(a, mapping) for a in e.delete)))
        for conj in split(schema.pre, fresh):
            params = schema.params + conj.params
            action = Schema(schema.name, params, And(conj.literals), schema.add, schema.delete,
                            schema.cost, span=schema.span)
            owner = len(pieces)
            pieces.append(_Piece("action", None, action, conj, len(schema.params), schema))
            for e in effects:
                for econj in split(e.condition, fresh):
                    eparams = params + e.params + econj.params
                    body = And(conj.literals + econj.literals)
                    pieces.append(_Piece("effect", owner,
                                         Schema(schema.name, eparams, body, e.add, e.delete,
                                                span=e.span),
                                         econj, len(params), schema))
    for axiom in domain.axioms:
        head = Atom(axiom.predicate, tuple(Variable(p.name, p.span) for p in axiom.params), axiom.span)
        for conj in split(axiom.body, fresh):
            rule = Schema(f"derive {axiom.predicate}", axiom.params + conj.params,
                          And(conj.literals), (head,), (), span=axiom.span)
            pieces.append(_Piece("rule", None, rule, conj, len(axiom.params), axiom))
    return pieces


def strata(domain: Domain) -> dict[str, int]:
    """Derived predicate -> stratum; refuses rules with negation in a cycle."""
    derived = {a.predicate for a in domain.axioms}
    level = dict.fromkeys(derived, 0)
    edges = []
    for axiom in domain.axioms:
        for atom, negated in atoms_with_polarity(axiom.body):
            if atom.predicate in derived:
                edges.append((atom.predicate, axiom.predicate, 1 if negated else 0, axiom))
    for _ in range(len(derived) + 1):
        changed = False
        for src, dst, step, axiom in edges:
            if level[dst] < level[src] + step:
                level[dst] = level[src] + step
                changed = True
                if level[dst] > len(derived):
                    raise UnsupportedFeature(
                        f"derived predicate {dst!r} depends negatively on itself (through "
                        f"{src!r}): the rules are not stratified", axiom.span)
        if not changed:
            break
    return level


def instantiate_adl(domain: Domain, problem: Problem, lift, typing, objects_of,
                    ground_operators, cost_of) -> tuple[GroundTask, dict]:
    """The ground task of an ADL problem (see the module docstring).  ``lift``,
    ``typing``, ``ground_operators`` and ``cost_of`` are the STRIPS path's
    helpers; returns the task and figures for the instantiation report."""
    pieces = normalise(domain)
    derived_preds = frozenset(a.predicate for a in domain.axioms)
    static_preds, complete_preds = _predicate_kinds(pieces, problem, derived_preds)
    kept = [p for p in pieces if _lifted(p, lift, typing, static_preds) is not None]
    init_atoms = [(a.predicate, *(t.name for t in a.args)) for a in problem.init]
    result = explore([p.lifted for p in kept], init_atoms, static_preds, complete_preds)
    facts = sorted(result.atoms)
    fact_id = {a: i for i, a in enumerate(facts)}
    level = strata(domain)
    stratum_of = {fact_id[a]: level[a[0]] for a in facts if a[0] in derived_preds}
    grounder = FormulaGrounder(fact_id, {a for a in init_atoms if a[0] in static_preds},
                               static_preds, objects_of, stratum_of, len(facts))
    found = dict(zip(map(id, kept), result.actions))

    def ground(kind):
        """(piece index, piece, ground action, positive, negative conditions) of
        each ground action of the pieces of ``kind`` whose complex parts can hold."""
        for index, p in enumerate(pieces):
            if p.kind != kind or p.lifted is None:
                continue
            for g in ground_operators(p.lifted, found[id(p)], static_preds, fact_id, 1,
                                      simplify=False):
                lits = grounder.conjunction(p.conjunct.complex,
                                            _binding(p.schema.params, g.args))
                if lits is not None:
                    yield index, p, g, set(g.pre) | lits[0], set(g.pre_neg) | lits[1]

    use_costs = domain.uses_costs and problem.metric is not None
    operators = _operators(ground, lambda p, args: cost_of(p.source, args, problem)
                           if use_costs else 1)
    axioms = [Axiom(head, tuple(sorted(pos)), tuple(sorted(neg)), stratum_of[head])
              for _, _, rule, pos, neg in ground("rule")
              for head in rule.add if head not in pos]  # p <- p, ...: adds nothing
    goal, goal_neg = _goal(grounder, problem)
    all_facts = facts + grounder.aux_facts
    if goal is None:  # statically false or unreachable: a goal fact nothing adds
        all_facts.append(GOAL_FACT)
        goal, goal_neg = (len(all_facts) - 1,), ()
    axioms = sorted(dict.fromkeys(axioms + grounder.axioms),
                    key=lambda a: (a.stratum, a.head, a.body, a.body_neg))
    derived = tuple(sorted({*stratum_of, *range(len(facts), len(facts) + len(grounder.aux_facts))}))
    init = 0
    for a in init_atoms:
        f = fact_id.get(a)
        if f is not None:
            init |= 1 << f
    task = GroundTask(
        facts=tuple(all_facts), operators=tuple(operators), init=init, goal=goal,
        goal_neg=goal_neg, unit_cost=all(o.cost == 1 for o in operators), name=problem.name,
        axioms=tuple(axioms), derived=derived)
    figures = {"conditional_effects": sum(len(o.effects) for o in operators),
               "axioms": len(axioms), "derived_facts": len(derived),
               "auxiliary_facts": len(grounder.aux_facts), "reachable_operators": len(operators)}
    return task, figures


def _predicate_kinds(pieces: list[_Piece], problem: Problem,
                     derived_preds: frozenset) -> tuple[frozenset, frozenset]:
    """(static predicates: in no effect and not derived; complete ones: in no
    add effect and not derived, all their atoms are known from the init)."""
    changed = set(derived_preds)
    added = set(derived_preds)
    used = set()
    for p in pieces:
        changed.update(a.predicate for a in (*p.schema.add, *p.schema.delete))
        added.update(a.predicate for a in p.schema.add)
        used.update(lit.atom.predicate if isinstance(lit, Not) else lit.predicate
                    for lit in p.conjunct.literals)
        for cx in p.conjunct.complex:
            used.update(a.predicate for a, _ in atoms_with_polarity(cx))
    used |= changed
    used.update(a.predicate for a in problem.init)
    used.update(a.predicate for a, _ in atoms_with_polarity(problem.goal))
    used.discard("=")
    return frozenset(used - changed), frozenset(used - added)


def _lifted(piece: _Piece, lift, typing, static_preds):
    piece.lifted = lift(piece.schema, typing, static_preds)
    return piece.lifted


def _operators(ground, cost) -> list[Operator]:
    """The ground operators, each with the conditional effects that extend its
    binding; an effect without a condition of its own joins the unconditional
    ones, one that can never fire is dropped."""
    table: dict[tuple, list] = {}  # (action piece, all arguments) -> [operator, effects]
    for index, p, op, pre, pre_neg in ground("action"):
        if not pre & pre_neg:
            table[index, op.args] = [op.replace(args=op.args[:p.visible],
                                                pre=tuple(sorted(pre)),
                                                pre_neg=tuple(sorted(pre_neg)),
                                                cost=cost(p, op.args)), []]
    for _, p, eff, pre, pre_neg in ground("effect"):
        entry = table.get((p.owner, eff.args[:p.visible]))
        if entry is None or not (eff.add or eff.delete):
            continue
        op = entry[0]
        pre -= set(op.pre)
        pre_neg -= set(op.pre_neg)
        if pre & pre_neg or pre & set(op.pre_neg) or pre_neg & set(op.pre):
            continue  # never fires
        if not pre and not pre_neg:  # fires whenever the operator applies
            entry[0] = op.replace(add=tuple(sorted({*op.add, *eff.add})),
                                  delete=tuple(sorted({*op.delete, *eff.delete})))
        else:
            entry[1].append(CondEffect(tuple(sorted(pre)), tuple(sorted(pre_neg)), eff.add,
                                       eff.delete))
    operators = []
    for op, effects in table.values():
        effects = tuple(dict.fromkeys(effects))
        add = set(op.add)
        if not effects:
            add -= set(op.pre)  # already true (no conditional delete can interfere)
        delete = set(op.delete) - set(op.add)
        if add or delete or effects:
            operators.append(op.replace(add=tuple(sorted(add)), delete=tuple(sorted(delete)),
                                        effects=effects))
    return operators


def _goal(grounder: FormulaGrounder, problem: Problem):
    """(positive, negative) goal fact ids, or (None, None) when the goal can never hold."""
    gf = grounder.ground(nnf(problem.goal), {})
    lits = None if gf == FALSE else grounder.literals(gf)
    if lits is None:
        return None, None
    return tuple(sorted(lits[0])), tuple(sorted(lits[1]))


def _binding(params, args) -> dict:
    return {p.name: a for p, a in zip(params, args)}
