"""Random small typed domains and problems (seeded) for differential tests."""
from __future__ import annotations

import random

from ocplan.pddl.ast import (And, Atom, Constant, Domain, Not, Parameter, PredicateDef, Problem,
                             Schema, TypeDef, Variable)


def random_task(seed: int) -> tuple[Domain, Problem]:
    rng = random.Random(seed)
    type_names = [f"t{i}" for i in range(rng.randint(0, 3))]
    typedefs = []
    for i, t in enumerate(type_names):
        parent = rng.choice(["object", *type_names[:i]])
        typedefs.append(TypeDef(t, parent))
    all_types = ["object", *type_names]

    def random_types() -> tuple[str, ...]:
        if len(all_types) > 2 and rng.random() < 0.2:
            return tuple(rng.sample(all_types[1:], 2))  # (either a b)
        return (rng.choice(all_types),)

    constants = tuple(Parameter(f"c{i}", random_types()) for i in range(rng.randint(0, 2)))
    objects = tuple(Parameter(f"o{i}", random_types()) for i in range(rng.randint(1, 4)))
    const_names = [c.name for c in constants]
    preds = {f"p{i}": rng.randint(0, 2) for i in range(rng.randint(2, 4))}

    schemas = []
    for si in range(rng.randint(1, 3)):
        params = tuple(Parameter(f"x{i}", random_types()) for i in range(rng.randint(0, 3)))
        terms = [Variable(p.name) for p in params] + [Constant(c) for c in const_names]

        def random_atom() -> Atom | None:
            name = rng.choice(sorted(preds))
            if preds[name] and not terms:
                return None
            return Atom(name, tuple(rng.choice(terms) for _ in range(preds[name])))
        pre = []
        for _ in range(rng.randint(0, 4)):
            if terms and rng.random() < 0.15:
                lit = Atom("=", (rng.choice(terms), rng.choice(terms)))
            else:
                lit = random_atom()
            if lit is None:
                continue
            pre.append(Not(lit) if rng.random() < 0.3 else lit)
        add = [a for a in (random_atom() for _ in range(rng.randint(1, 2))) if a is not None]
        delete = [a for a in (random_atom() for _ in range(rng.randint(0, 2))) if a is not None]
        schemas.append(Schema(f"a{si}", params, And(tuple(pre)), tuple(add), tuple(delete),
                              rng.randint(0, 3)))

    names = [o.name for o in objects] + const_names
    init = []
    for name, arity in sorted(preds.items()):
        for _ in range(rng.randint(0, 4)):
            init.append(Atom(name, tuple(Constant(rng.choice(names)) for _ in range(arity))))
    goal = []
    for _ in range(rng.randint(1, 3)):
        name = rng.choice(sorted(preds))
        a = Atom(name, tuple(Constant(rng.choice(names)) for _ in range(preds[name])))
        goal.append(Not(a) if rng.random() < 0.25 else a)
    domain = Domain(name="rand", types=tuple(typedefs), constants=constants,
                    predicates=tuple(PredicateDef(n, tuple(Parameter(f"a{i}") for i in range(k)))
                                     for n, k in sorted(preds.items())),
                    schemas=tuple(schemas), uses_costs=True)
    problem = Problem(name=f"rand-{seed}", domain="rand", objects=objects, init=tuple(init),
                      goal=And(tuple(goal)), metric="minimize (total-cost)")
    return domain, problem


def random_invariant_task(seed: int) -> tuple[Domain, Problem]:
    """Random tasks around a predicate that is usually single-valued,
    ``(at ?thing ?place)``: most schemas move a thing (require, delete and add
    an ``at`` atom with the same thing), some swap two things' places (two
    adds), some break the invariant, and preconditions often name two ``at``
    atoms that may share the thing.  Objects and parameters are sometimes
    typed, so that type reasoning in the invariant proofs is exercised."""
    rng = random.Random(seed)
    typed = rng.random() < 0.5
    kinds = ("thing", "place")
    objects = tuple(Parameter(f"o{i}", (rng.choice(kinds),) if typed else ("object",))
                    for i in range(rng.randint(2, 4)))
    names = [o.name for o in objects]

    def ptype() -> tuple[str, ...]:
        return (rng.choice(("object", *kinds)),) if typed else ("object",)
    schemas = []
    for si in range(rng.randint(1, 3)):
        n = rng.randint(2, 4)
        params = tuple(Parameter(f"x{i}", ptype()) for i in range(n))
        v = [Variable(p.name) for p in params]
        pre = [Atom("at", (v[0], v[1]))]
        add, delete = [], []
        kind = rng.random()
        if kind < 0.5:  # a move: keeps the invariant
            add.append(Atom("at", (v[0], rng.choice(v))))
            delete.append(pre[0])
        elif kind < 0.65 and n >= 4:  # a swap: keeps it too
            pre.append(Atom("at", (v[2], v[3])))
            delete += [pre[0], pre[1]]
            add += [Atom("at", (v[0], v[3])), Atom("at", (v[2], v[1]))]
        elif kind < 0.75:  # moves one thing to two places: breaks it
            delete.append(pre[0])
            add += [Atom("at", (v[0], rng.choice(v))), Atom("at", (v[0], rng.choice(v)))]
        elif kind < 0.87:  # adds without deleting: breaks it
            add.append(Atom("at", (rng.choice(v), rng.choice(v))))
        else:
            add.append(Atom("flag", (rng.choice(v),)))
        for _ in range(rng.randint(0, 2)):
            pre.append(Atom("at", (rng.choice(v), rng.choice(v))))
        if rng.random() < 0.3:
            pre.append(Not(Atom("=", (rng.choice(v), rng.choice(v)))))
        if rng.random() < 0.3:
            pre.append(Not(Atom("flag", (rng.choice(v),))))
        if rng.random() < 0.3:
            add.append(Atom("flag", (rng.choice(v),)))
        schemas.append(Schema(f"m{si}", params, And(tuple(pre)), tuple(add), tuple(delete)))
    init = []
    for o in names:
        if rng.random() < 0.8:
            init.append(Atom("at", (Constant(o), Constant(rng.choice(names)))))
    if rng.random() < 0.1:  # an initial state that already breaks it
        init.append(Atom("at", (Constant(names[0]), Constant(names[-1]))))
        init.append(Atom("at", (Constant(names[0]), Constant(names[-2]))))
    goal = [Atom("at", (Constant(rng.choice(names)), Constant(rng.choice(names))))]
    domain = Domain(name="inv", types=tuple(TypeDef(k) for k in kinds) if typed else (),
                    predicates=(PredicateDef("at", (Parameter("a"), Parameter("b"))),
                                PredicateDef("flag", (Parameter("a"),))),
                    schemas=tuple(schemas))
    problem = Problem(name=f"inv-{seed}", domain="inv", objects=objects, init=tuple(init),
                      goal=And(tuple(goal)))
    return domain, problem
