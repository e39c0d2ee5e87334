"""Instantiation: from a PDDL domain and problem to a ground STRIPS task.

``instantiate(domain, problem)`` produces only the ground operators that
relaxed reachability (``ocplan.task.reachability``) finds reachable, with
static facts compiled away:

* Types become filters on parameters (static unary relations); ``either``
  types are unions; an untyped domain has every object of type ``object``.
* Static predicates (in no effect) are evaluated while joining and never
  become facts.  Operators with a false static precondition are never made;
  true static preconditions are dropped.  Negative static preconditions and
  (in)equalities are evaluated too.
* Negative preconditions on fluents become ``pre_neg``, except on atoms that
  can never become true (always satisfied, dropped).
* Fact ids are the positions of the sorted ground atoms; operator ids follow
  (schema order, argument tuple).  No id depends on set iteration order, so
  the task is identical under every ``PYTHONHASHSEED``.
* PDDL applies deletes before adds, so a fact both deleted and added stays
  true: such facts are removed from the operator's delete list.  Effects that
  cannot change a state are dropped too: adding a precondition, deleting a
  fact the operator requires to be false.  (This lets relevance analysis see
  that, e.g., rovers' communicate actions only re-add what they need.)
* Operators without effects are dropped, and so (by default) are operators
  whose preconditions are mutex under invariants proved by
  ``ocplan.task.invariants``; neither kind can be useful in a plan.
* A goal that can never hold stays visible: an unreachable goal atom is kept
  as a fact no operator adds, and a statically false goal literal becomes the
  goal fact ``FALSE_GOAL`` (never added).
"""
from __future__ import annotations

import time
from collections.abc import Iterable

from ocplan.errors import PDDLSemanticError, UnsupportedFeature
from ocplan.pddl.ast import (Atom, Constant, Domain, Not, Problem, Schema, Variable,
                             is_conjunction, literals)
from ocplan.records import Record
from ocplan.task.invariants import (initially_true, lifted_candidates, lifted_proof,
                                    mutex_filters, prune_mutex_operators)
from ocplan.task.reachability import LiftedAction, explore
from ocplan.task.simplify import relevance, restrict_to_reachable
from ocplan.task.strips import GroundAtom, GroundTask, Operator

# The goal fact of a task whose goal is statically false.  The colon keeps it
# apart from every PDDL name.
FALSE_GOAL: GroundAtom = ("ocplan:false-goal",)


class InstantiationStats(Record):
    """Figures for ``ocplan solve`` statistics."""

    facts: int                 # facts in the task
    operators: int             # operators in the task
    reachable_operators: int   # relaxed-reachable (mutexes proved on the schemas excluded)
    mutex_operators: int       # removed later: mutex by the ground check, or unreachable after
    no_effect_operators: int   # removed because they change nothing
    static_atoms: int          # initial atoms of static predicates, compiled away
    seconds: float             # wall time of instantiate()
    conditional_effects: int = 0   # ADL: ground conditional effects
    axioms: int = 0                # ADL: ground rules of derived facts
    derived_facts: int = 0         # ADL: derived facts (auxiliary ones included)
    auxiliary_facts: int = 0       # ADL: derived facts made for disjunctions

    def as_dict(self) -> dict:
        out = {
            "facts": self.facts,
            "operators": self.operators,
            "reachable_operators": self.reachable_operators,
            "mutex_operators": self.mutex_operators,
            "no_effect_operators": self.no_effect_operators,
            "static_atoms": self.static_atoms,
            "instantiate_s": round(self.seconds, 6),
        }
        if self.conditional_effects or self.axioms:
            out.update(conditional_effects=self.conditional_effects, axioms=self.axioms,
                       derived_facts=self.derived_facts, auxiliary_facts=self.auxiliary_facts)
        return out


def instantiate(domain: Domain, problem: Problem, *, prune_irrelevant: bool = False,
                prune_mutex: bool = True) -> GroundTask:
    """The ground task of ``problem``: reachable operators only, statics compiled
    away, deterministic ids.  ``prune_mutex`` drops operators whose
    preconditions can never hold together (``ocplan.task.invariants``);
    ``prune_irrelevant`` also drops operators and facts that cannot matter for
    the goal (``ocplan.task.simplify.relevance``)."""
    start = time.perf_counter()
    objects = _objects(domain, problem)
    typing = _TypeTable(domain, objects)
    cost_of = _function_costs(problem)
    if not (domain.is_strips() and is_conjunction(problem.goal)):
        return _instantiate_adl(domain, problem, typing, cost_of, start)
    return _instantiate_strips(domain, problem, typing, cost_of, start, prune_irrelevant, prune_mutex)


def _instantiate_strips(domain: Domain, problem: Problem, typing: "_TypeTable", cost_of,
                        start: float, prune_irrelevant: bool, prune_mutex: bool) -> GroundTask:
    """The STRIPS path: join, ground, prune, number."""
    static_preds, complete_preds = _static_predicates(domain, problem)
    lifted, kept_schemas = _lifted_actions(domain, typing, static_preds)
    init_atoms = [_ground(a) for a in problem.init]
    lifted, result, groups = _reachable_actions(lifted, init_atoms, static_preds, complete_preds,
                                                prune_mutex)
    static_init = {a for a in init_atoms if a[0] in static_preds}
    goal, goal_neg, goal_only = _goal(problem, result.atoms, static_preds, static_init)
    facts = tuple(sorted(result.atoms | goal_only))
    fact_id = {atom: i for i, atom in enumerate(facts)}
    operators = _all_ground_operators(domain, problem, lifted, kept_schemas, result.actions,
                                      static_preds, fact_id, goal_only, cost_of)
    parts = _TaskParts(facts, operators, {fact_id[a] for a in init_atoms if a in fact_id},
                       {fact_id[a] for a in goal}, {fact_id[a] for a in goal_neg})
    reachable = len(parts.operators)
    without_effect = _drop_operators_without_effect(parts)
    if groups:
        _prune_mutex_operators(parts, groups)
    task = parts.task(problem.name)
    if prune_irrelevant:
        task = relevance(task)
    stats = InstantiationStats(
        facts=task.n_facts,
        operators=len(task.operators),
        reachable_operators=reachable,
        mutex_operators=reachable - without_effect - len(parts.operators),
        no_effect_operators=without_effect,
        static_atoms=len(static_init),
        seconds=time.perf_counter() - start,
    )
    object.__setattr__(task, "stats", stats)
    return task


def _static_predicates(domain: Domain, problem: Problem) -> tuple[frozenset, frozenset]:
    """(predicates no schema adds or deletes, predicates no schema adds), among those used."""
    added = {a.predicate for s in domain.schemas for a in s.add}
    deleted = {a.predicate for s in domain.schemas for a in s.delete}
    used = {a.predicate for s in domain.schemas for a in _schema_atoms(s)}
    used |= {a.predicate for a in problem.init}
    used |= {lit.predicate if isinstance(lit, Atom) else lit.atom.predicate
             for lit in literals(problem.goal)}
    used.discard("=")
    static_preds = frozenset(p for p in used if p not in added and p not in deleted)
    complete_preds = frozenset(p for p in used if p not in added)
    return static_preds, complete_preds


def _lifted_actions(domain: Domain, typing: "_TypeTable",
                    static_preds: frozenset) -> tuple[list[LiftedAction], list[Schema]]:
    """The join's view of each schema that can have a ground action, and those schemas."""
    lifted: list[LiftedAction] = []
    kept_schemas: list[Schema] = []
    for schema in domain.schemas:
        action = _lift(schema, typing, static_preds)
        if action is not None:
            lifted.append(action)
            kept_schemas.append(schema)
    return lifted, kept_schemas


def _reachable_actions(lifted: list[LiftedAction], init_atoms: list[GroundAtom],
                       static_preds: frozenset, complete_preds: frozenset, prune_mutex: bool):
    """Relaxed reachability, with the mutex invariants proved on the schemas as join filters.

    Returns (the lifted actions with their filters, the exploration's result,
    the candidate invariants left for the ground check)."""
    # Invariants proved on the schemas let the join itself skip bindings whose
    # preconditions are mutex; the others wait for the ground check.
    groups: list = []
    proven: list = []
    if prune_mutex:
        initial = set(init_atoms)
        groups = [g for g in lifted_candidates(lifted) if initially_true(g, initial)]
        proven = [g for g in groups if lifted_proof(g, lifted)]
        if proven:
            lifted = [a.replace(mutex=mutex_filters(proven, a)) for a in lifted]
        groups = [g for g in groups if g not in proven]
    result = explore(lifted, init_atoms, static_preds, complete_preds)
    if groups:
        # Every operator applicable in a reachable state is among the relaxed-
        # reachable ones, so the values each parameter takes there are a sound,
        # often much finer, "type" for the proof: in an untyped domain it can
        # show that a location is never `air`.  A second, filtered join pays
        # off when that proves more.
        observed = [a.replace(param_types=_observed_values(a, found))
                    for a, found in zip(lifted, result.actions)]
        more = [g for g in groups if lifted_proof(g, observed)]
        if more:
            proven += more
            groups = [g for g in groups if g not in more]
            lifted = [a.replace(mutex=mutex_filters(proven, a)) for a in lifted]
            result = explore(lifted, init_atoms, static_preds, complete_preds)
    return lifted, result, groups


def _all_ground_operators(domain: Domain, problem: Problem, lifted: list[LiftedAction],
                          schemas: list[Schema], found_per_action, static_preds: frozenset,
                          fact_id: dict, goal_only: set, cost_of) -> list[Operator]:
    """The operators of every schema, in schema order, with their costs."""
    # Deletes and negative preconditions only matter on atoms that can become
    # true, which excludes the unreachable goal atoms.
    reachable_id = dict(fact_id)
    for atom in goal_only:
        del reachable_id[atom]
    use_costs = domain.uses_costs and problem.metric is not None
    operators: list[Operator] = []
    for action, schema, found in zip(lifted, schemas, found_per_action):
        cost = schema.cost if use_costs else 1
        ground = _ground_operators(action, found, static_preds, reachable_id, cost)
        if use_costs and schema.cost_function is not None:
            ground = [o.replace(cost=cost_of(schema, o.args, problem)) for o in ground]
        operators.extend(ground)
    return operators


class _TaskParts:
    """Facts, operators and the initial and goal fact ids while operators are pruned."""

    def __init__(self, facts: tuple, operators: list[Operator], init_ids: set, goal_ids: set,
                 goal_neg_ids: set):
        self.facts = facts
        self.operators = operators
        self.init_ids = init_ids
        self.goal_ids = goal_ids
        self.goal_neg_ids = goal_neg_ids

    def task(self, name: str) -> GroundTask:
        init_state = 0
        for i in self.init_ids:
            init_state |= 1 << i
        return GroundTask(
            facts=self.facts,
            operators=tuple(self.operators),
            init=init_state,
            goal=tuple(sorted(self.goal_ids)),
            goal_neg=tuple(sorted(self.goal_neg_ids)),
            unit_cost=all(o.cost == 1 for o in self.operators),
            name=name,
        )


def _drop_operators_without_effect(parts: _TaskParts) -> int:
    """An operator without effects never changes a state: no plan needs it.  How many went."""
    before = len(parts.operators)
    parts.operators = [o for o in parts.operators if o.add or o.delete]
    return before - len(parts.operators)


def _prune_mutex_operators(parts: _TaskParts, groups: list) -> None:
    """Drop the operators whose preconditions the ground check proves mutex, then what
    became unreachable with them (renumbering the facts)."""
    before = len(parts.operators)
    parts.operators = prune_mutex_operators(parts.facts, parts.operators, parts.init_ids, groups)
    if len(parts.operators) < before:
        # Removed operators may have been the only way to reach some facts.
        parts.facts, parts.operators, new_id = restrict_to_reachable(
            parts.facts, parts.operators, parts.init_ids, parts.goal_ids)
        if new_id is not None:
            parts.init_ids = {new_id[i] for i in parts.init_ids if i in new_id}
            parts.goal_ids = {new_id[i] for i in parts.goal_ids}
            parts.goal_neg_ids = {new_id[i] for i in parts.goal_neg_ids if i in new_id}


def _instantiate_adl(domain: Domain, problem: Problem, typing: "_TypeTable", cost_of,
                     start: float) -> GroundTask:
    from ocplan.task.adl import instantiate_adl  # only ADL tasks pay for its import

    task, figures = instantiate_adl(domain, problem, _lift, typing,
                                    lambda types: typing.of(types)[1], _ground_operators,
                                    cost_of)
    stats = InstantiationStats(
        facts=task.n_facts, operators=len(task.operators),
        reachable_operators=figures["reachable_operators"], mutex_operators=0,
        no_effect_operators=0, static_atoms=0, seconds=time.perf_counter() - start,
        conditional_effects=figures["conditional_effects"], axioms=figures["axioms"],
        derived_facts=figures["derived_facts"], auxiliary_facts=figures["auxiliary_facts"])
    object.__setattr__(task, "stats", stats)
    return task


def _function_costs(problem: Problem):
    """``cost_of(schema, args, problem)``: the value of the schema's cost term
    ``(f ?x ...)`` for the operator's arguments, from the problem's init."""
    values = {(v.term.predicate, *(t.name for t in v.term.args)): v
              for v in problem.functions}

    def cost_of(schema: Schema, args: tuple, problem: Problem) -> int:
        term = schema.cost_function
        if term is None:
            return schema.cost
        binding = {p.name: a for p, a in zip(schema.params, args)}
        key = (term.predicate, *(binding[t.name] if isinstance(t, Variable) else t.name
                                 for t in term.args))
        value = values.get(key)
        if value is None:
            raise PDDLSemanticError(
                f"action {schema.name!r} costs ({' '.join(key)}), which the problem's "
                f":init does not give", term.span)
        if value.value < 0 or value.value != int(value.value):
            raise UnsupportedFeature(
                f"action costs must be non-negative integers, but ({' '.join(key)}) = "
                f"{value.value}", value.span)
        return int(value.value)

    return cost_of


# --- objects and types -------------------------------------------------------

def _objects(domain: Domain, problem: Problem) -> dict[str, tuple[str, ...]]:
    """Every object and domain constant -> its declared types (merged when a
    name is declared twice), in name order."""
    declared: dict[str, list[str]] = {}
    for p in (*domain.constants, *problem.objects):
        types = declared.setdefault(p.name, [])
        for t in p.types:
            if t not in types:
                types.append(t)
    return {name: tuple(declared[name]) for name in sorted(declared)}


class _TypeTable:
    """Which objects belong to a parameter's type (or ``either`` types)."""

    def __init__(self, domain: Domain, objects: dict[str, tuple[str, ...]]):
        supertypes = domain.supertypes()
        self.all_objects = tuple(objects)  # already sorted
        self._members: dict[str, set[str]] = {}
        for name, types in objects.items():
            for t in types:
                for sup in supertypes.get(t, (t, "object")):
                    self._members.setdefault(sup, set()).add(name)
        self._cache: dict[tuple[str, ...], tuple[frozenset | None, tuple[str, ...]]] = {}

    def of(self, types: tuple[str, ...]) -> tuple[frozenset | None, tuple[str, ...]]:
        """(member set, or None when every object qualifies; sorted members)."""
        hit = self._cache.get(types)
        if hit is None:
            if "object" in types:
                hit = (None, self.all_objects)
            else:
                members: set[str] = set()
                for t in types:
                    members |= self._members.get(t, set())
                hit = (frozenset(members), tuple(sorted(members)))
            self._cache[types] = hit
        return hit


# --- schemas -----------------------------------------------------------------

def _schema_atoms(schema: Schema) -> Iterable[Atom]:
    for lit in literals(schema.pre):
        yield lit if isinstance(lit, Atom) else lit.atom
    yield from schema.add
    yield from schema.delete


def _lift(schema: Schema, typing: _TypeTable, static_preds: frozenset) -> LiftedAction | None:
    """The join's view of ``schema``; None when a precondition over constants
    alone is false, so the schema has no ground action at all."""
    params = {p.name: i for i, p in enumerate(schema.params)}
    n = len(schema.params)
    presets: list[str] = []
    preset_slot: dict[str, int] = {}

    def preset(value: str) -> int:
        if value not in preset_slot:
            preset_slot[value] = n + len(presets)
            presets.append(value)
        return preset_slot[value]

    def slot(term) -> int:
        if isinstance(term, Variable):
            if term.name not in params:
                raise PDDLSemanticError(
                    f"action '{schema.name}' uses undeclared parameter ?{term.name}", term.span)
            return params[term.name]
        return preset(term.name)

    def compile_atom(atom: Atom) -> tuple[str, tuple[int, ...]]:
        preset(atom.predicate)  # lets a ground atom be one itemgetter call
        return atom.predicate, tuple(slot(t) for t in atom.args)

    pos, neg_static, neg_fluent, equal, different = [], [], [], [], []
    for lit in literals(schema.pre):
        negated = isinstance(lit, Not)
        atom = lit.atom if negated else lit
        if atom.predicate == "=":
            if len(atom.args) != 2:
                raise PDDLSemanticError("equality takes two arguments", atom.span)
            x, y = (slot(t) for t in atom.args)
            if x == y:
                if negated:
                    return None  # (not (= ?x ?x))
                continue
            if x >= n and y >= n:  # two constants
                if (presets[x - n] == presets[y - n]) == negated:
                    return None
                continue
            (different if negated else equal).append((x, y))
        elif negated:
            (neg_static if atom.predicate in static_preds else neg_fluent).append(compile_atom(atom))
        else:
            pos.append(compile_atom(atom))
    add = [compile_atom(a) for a in schema.add]
    delete = [compile_atom(a) for a in schema.delete]

    param_types, param_objects = [], []
    for p in schema.params:
        members, ordered = typing.of(p.types)
        param_types.append(members)
        param_objects.append(ordered)
    return LiftedAction(
        name=schema.name,
        n_params=n,
        slot_values=(None,) * n + tuple(presets),
        param_types=tuple(param_types),
        param_objects=tuple(param_objects),
        pos=_unique(pos),
        neg_static=_unique(neg_static),
        neg_fluent=_unique(neg_fluent),
        equal=_unique(equal),
        different=_unique(different),
        add=_unique(add),
        delete=_unique(delete),
    )


def _observed_values(action: LiftedAction, found: set) -> tuple:
    """Per parameter, the objects it takes in the reachable ground actions."""
    values: list[set] = [set() for _ in range(action.n_params)]
    for args in found:
        for v, a in zip(values, args):
            v.add(a)
    return tuple(frozenset(v) for v in values)


def _unique(items: list) -> tuple:
    return tuple(dict.fromkeys(items))


def _ground(atom: Atom) -> GroundAtom:
    for t in atom.args:
        if not isinstance(t, Constant):
            raise PDDLSemanticError(f"variable {t} in a ground atom {atom}", atom.span)
    return (atom.predicate, *(t.name for t in atom.args))


def _ground_operators(action: LiftedAction, found: set, static_preds: frozenset,
                      fact_id: dict, cost: int, simplify: bool = True) -> list[Operator]:
    """The operators of one schema, in argument order.  ``fact_id`` holds the
    atoms that can become true; an effect or negative precondition on any
    other atom is dropped (it cannot change or falsify a state).  Without
    ``simplify``, adds of preconditions stay (a conditional effect of the
    same step might delete them: the add must win)."""
    if len(found) < COMPILE_BUILDER_AT:
        build = _interpreted_builder(action, static_preds, simplify)
    else:
        build = _operator_builder(action, static_preds, simplify)
    return build(sorted(found), fact_id, fact_id.get, Operator, cost)


# Generating and compiling a builder costs about half a millisecond, as much as
# building some tens of operators in the interpreted loop: below this many
# operators the loop is cheaper (ADL tasks have many small pieces).
COMPILE_BUILDER_AT = 64


def _interpreted_builder(action: LiftedAction, static_preds: frozenset, simplify: bool = True):
    """The same function as ``_operator_builder`` makes, as a plain loop over
    the atom templates (for few operators; tests check that both agree)."""
    n = action.n_params
    presets = list(action.slot_values[n:])
    pos = [(p, s) for p, s in action.pos if p not in static_preds]

    def build(arg_tuples, fid, get, Operator, cost):
        out = []
        for args in arg_tuples:
            b = [*args, *presets]

            def ids(templates, lookup):
                return {lookup((pred, *[b[i] for i in slots])) for pred, slots in templates}

            pre = ids(pos, fid.__getitem__)
            add = ids(action.add, fid.__getitem__)
            delete = ids(action.delete, get)
            delete.discard(None)  # atoms that never become true
            delete -= add  # deletes first, then adds: a fact in both stays true
            if simplify:
                add -= pre  # already true
            pre_neg = ids(action.neg_fluent, get)
            pre_neg.discard(None)
            delete -= pre_neg  # already false
            out.append(Operator(action.name, args, tuple(sorted(pre)), tuple(sorted(pre_neg)),
                                tuple(sorted(add)), tuple(sorted(delete)), cost))
        return out

    return build


def _operator_builder(action: LiftedAction, static_preds: frozenset, simplify: bool = True):
    """A function that turns argument tuples into ``Operator`` objects.

    It is generated as Python source, because this loop runs once per
    operator (tens of thousands of times) and an interpreted loop over atom
    templates was most of instantiation's time.  The generated code unpacks
    the arguments into locals ``v0, v1, ...``, looks each distinct atom up
    once (``f0, f1, ...``; a delete effect is usually also a precondition),
    and applies the effect rules (delete before add; no effects that cannot
    change a state)."""
    n = action.n_params
    lines: list[str] = []
    local_of: dict[tuple, str] = {}

    def term(s: int) -> str:
        return f"v{s}" if s < n else repr(action.slot_values[s])

    def fact(pred: str, slots: tuple, may_be_missing: bool) -> str:
        key = (pred, slots)
        if key not in local_of:
            local_of[key] = name = f"f{len(local_of)}"
            atom = "(" + ", ".join([repr(pred), *map(term, slots)]) + ",)"
            lookup = f"get({atom})" if may_be_missing else f"fid[{atom}]"
            lines.append(f"        {name} = {lookup}")
        return local_of[key]

    def display(names: list[str]) -> str:
        return "{" + ", ".join(dict.fromkeys(names)) + "}" if names else "set()"

    pre = [fact(p, s, False) for p, s in action.pos if p not in static_preds]
    add = [fact(p, s, False) for p, s in action.add]
    pre_neg = [fact(p, s, True) for p, s in action.neg_fluent]
    delete = [fact(p, s, True) for p, s in action.delete]
    body = [
        f"        ({''.join(f'v{i}, ' for i in range(n))}) = args" if n else "",
        *lines,
        f"        pre = {display(pre)}",
        f"        add = {display(add)}",
        f"        delete = {display(delete)}",
        "        delete.discard(None)  # atoms that never become true",
        "        delete -= add  # deletes first, then adds: a fact in both stays true",
        "        add -= pre  # already true" if simplify else "",
    ]
    if pre_neg:
        body += [f"        pre_neg = {display(pre_neg)}",
                 "        pre_neg.discard(None)",
                 "        delete -= pre_neg  # already false",
                 "        pre_neg = tuple(sorted(pre_neg))"]
    else:
        body.append("        pre_neg = ()")
    source = "\n".join([
        "def build(arg_tuples, fid, get, Operator, cost):",
        "    out = []",
        "    for args in arg_tuples:",
        *body,
        f"        out.append(Operator({action.name!r}, args, tuple(sorted(pre)), pre_neg,",
        "                            tuple(sorted(add)), tuple(sorted(delete)), cost))",
        "    return out",
        "",
    ])
    namespace: dict = {}
    exec(compile(source, f"<instantiate {action.name}>", "exec"), namespace)
    return namespace["build"]


# --- goal ----------------------------------------------------------------------

def _goal(problem: Problem, reached: set, static_preds: frozenset,
          static_init: set) -> tuple[list, list, set]:
    """(positive goal atoms, negative goal atoms, goal atoms that are facts only
    because the goal names them)."""
    goal, goal_neg = [], []
    goal_only: set = set()
    statically_false = False
    for lit in literals(problem.goal):
        negated = isinstance(lit, Not)
        atom = _ground(lit.atom if negated else lit)
        if atom[0] == "=":
            if (atom[1] == atom[2]) == negated:
                statically_false = True
        elif atom[0] in static_preds:
            if (atom in static_init) == negated:
                statically_false = True
        elif negated:
            if atom in reached:  # else it is never true: always satisfied
                goal_neg.append(atom)
        else:
            goal.append(atom)
            if atom not in reached:
                goal_only.add(atom)  # unreachable: kept so the search sees it
    if statically_false:
        goal.append(FALSE_GOAL)
        goal_only.add(FALSE_GOAL)
    return goal, goal_neg, goal_only
