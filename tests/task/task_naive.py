"""A deliberately naive reference instantiator for differential tests: every
schema is tried on the full cartesian product of its parameters' objects in
each round of a relaxed fix point.  Exponential, so only for tiny tasks; it
shares no code with ocplan.task.instantiate."""
from __future__ import annotations

import itertools

from ocplan.pddl.ast import Atom, Domain, Not, Problem, Variable, literals


def _objects_of(domain: Domain, problem: Problem) -> dict[str, set[str]]:
    sup = domain.supertypes()
    members: dict[str, set[str]] = {}
    for p in (*domain.constants, *problem.objects):
        for t in p.types:
            for s in sup.get(t, (t, "object")):
                members.setdefault(s, set()).add(p.name)
    return members


def naive_reachable(domain: Domain, problem: Problem) -> dict[tuple, dict]:
    """(schema name, args) -> {"pre", "pre_neg", "add", "delete"} as sets of
    ground atoms, for every relaxed-reachable ground action, with static atoms
    (of predicates in no effect) removed from ``pre``, statically true
    negative literals removed from ``pre_neg``, and the effects that cannot
    change a state removed (adds of preconditions, deletes of added facts or
    of facts required false); actions without effects are left out."""
    members = _objects_of(domain, problem)
    everything = members.get("object", set())
    effect_preds = {a.predicate for s in domain.schemas for a in (*s.add, *s.delete)}
    init = {(a.predicate, *(t.name for t in a.args)) for a in problem.init}
    reached = set(init)
    result: dict[tuple, dict] = {}
    changed = True
    while changed:
        changed = False
        for s in domain.schemas:
            names = [p.name for p in s.params]
            domains = []
            for p in s.params:
                objs = set()
                for t in p.types:
                    objs |= everything if t == "object" else members.get(t, set())
                domains.append(sorted(objs))
            for values in itertools.product(*domains):
                env = dict(zip(names, values))

                def g(atom: Atom) -> tuple:
                    return (atom.predicate, *(env[t.name] if isinstance(t, Variable) else t.name
                                              for t in atom.args))
                ok = True
                pre, pre_neg = set(), set()
                for lit in literals(s.pre):
                    neg = isinstance(lit, Not)
                    a = g(lit.atom if neg else lit)
                    if a[0] == "=":
                        if (a[1] == a[2]) == neg:
                            ok = False
                    elif neg:
                        if a[0] not in effect_preds:
                            ok = ok and a not in init
                        else:
                            pre_neg.add(a)
                    else:
                        if a not in reached:
                            ok = False
                        elif a[0] in effect_preds:
                            pre.add(a)
                if not ok or (pre & pre_neg):
                    continue
                key = (s.name, tuple(values))
                if key not in result:
                    add = {g(a) for a in s.add}
                    result[key] = {"pre": pre, "pre_neg": pre_neg, "add": add - pre,
                                   "delete": {g(a) for a in s.delete} - add - pre_neg}
                    if not add <= reached:
                        reached |= add
                        changed = True
    # Negative literals and deletes on atoms that never become true are dropped,
    # and so are the actions left without effects.
    for entry in result.values():
        entry["pre_neg"] &= reached
        entry["delete"] &= reached
    return {k: e for k, e in result.items() if e["add"] or e["delete"]}
