"""ADL: normalisation, instantiation and search against a brute-force reference.

Each small domain below exercises some ADL constructs; ocplan's optimal cost
must equal the reference's (tests/task/adl_reference.py, an independent
breadth-first search over the ADL semantics), and every plan of every
configuration must replay in the reference.
"""
from __future__ import annotations

import random

import pytest
from hypothesis import given, settings, strategies as st

from ocplan.api import solve
from ocplan.errors import UnsupportedFeature
from ocplan.pddl import ast
from ocplan.pddl.parser import parse_domain, parse_problem
from ocplan.search.result import Status
from ocplan.task.instantiate import instantiate
from ocplan.task.normalize import Fresh, nnf, split

from adl_reference import Reference

BRIEFCASE = """
(define (domain briefcase)
  (:requirements :adl)
  (:types portable location)
  (:predicates (at-b ?l - location) (at ?o - portable ?l - location) (in ?o - portable))
  (:action move :parameters (?from ?to - location)
    :precondition (and (at-b ?from) (not (= ?from ?to)))
    :effect (and (at-b ?to) (not (at-b ?from))
                 (forall (?o - portable) (when (in ?o) (and (at ?o ?to) (not (at ?o ?from)))))))
  (:action put-in :parameters (?o - portable ?l - location)
    :precondition (and (at ?o ?l) (at-b ?l) (not (in ?o)))
    :effect (in ?o))
  (:action take-out :parameters (?o - portable)
    :precondition (in ?o) :effect (not (in ?o))))
"""
BRIEFCASE_P = """
(define (problem b1) (:domain briefcase)
  (:objects home office park - location d1 d2 - portable)
  (:init (at-b home) (at d1 home) (at d2 park))
  (:goal (and (at-b home) (forall (?o - portable) (and (at ?o office) (not (in ?o)))))))
"""

DOORS = """
(define (domain doors)
  (:requirements :adl)
  (:types key door room)
  (:predicates (in ?r - room) (has ?k - key) (fits ?k - key ?d - door) (locked ?d - door)
               (connects ?d - door ?a - room ?b - room) (lies ?k - key ?r - room))
  (:action go :parameters (?d - door ?a ?b - room)
    :precondition (and (in ?a) (or (connects ?d ?a ?b) (connects ?d ?b ?a))
                       (imply (locked ?d) (exists (?k - key) (and (has ?k) (fits ?k ?d)))))
    :effect (and (in ?b) (not (in ?a))))
  (:action take :parameters (?k - key ?r - room)
    :precondition (and (in ?r) (lies ?k ?r))
    :effect (and (has ?k) (not (lies ?k ?r)))))
"""
DOORS_P = """
(define (problem d1) (:domain doors)
  (:objects k1 k2 k3 - key d1 d2 d3 - door r1 r2 r3 r4 - room)
  (:init (in r1) (locked d2) (locked d3) (fits k1 d2) (fits k2 d3)
         (connects d1 r1 r2) (connects d2 r2 r3) (connects d3 r4 r3)
         (lies k1 r2) (lies k2 r3) (lies k3 r1))
  (:goal (and (in r4) (exists (?k - key) (not (has ?k))))))
"""
DOORS_P2 = DOORS_P.replace("(exists (?k - key) (not (has ?k)))", "(forall (?k - key) (has ?k))")

TOWERS = """
(define (domain towers)
  (:requirements :adl :derived-predicates)
  (:types block)
  (:predicates (on ?x ?y - block) (ontable ?x - block) (holding ?x - block) (handempty)
               (clear ?x - block) (above ?x ?y - block) (red ?x - block) (ok))
  (:derived (clear ?x - block) (and (not (holding ?x)) (not (exists (?y - block) (on ?y ?x)))))
  (:derived (above ?x ?y - block)
     (or (on ?x ?y) (exists (?z - block) (and (on ?x ?z) (above ?z ?y)))))
  (:derived (ok) (forall (?x - block) (imply (red ?x) (not (exists (?y - block) (above ?y ?x))))))
  (:action pick :parameters (?x - block)
    :precondition (and (clear ?x) (ontable ?x) (handempty))
    :effect (and (holding ?x) (not (ontable ?x)) (not (handempty))))
  (:action unstack :parameters (?x ?y - block)
    :precondition (and (clear ?x) (on ?x ?y) (handempty))
    :effect (and (holding ?x) (not (on ?x ?y)) (not (handempty))))
  (:action put :parameters (?x - block)
    :precondition (holding ?x)
    :effect (and (ontable ?x) (handempty) (not (holding ?x))))
  (:action stack :parameters (?x ?y - block)
    :precondition (and (holding ?x) (clear ?y))
    :effect (and (on ?x ?y) (handempty) (not (holding ?x)))))
"""
TOWERS_P = """
(define (problem t1) (:domain towers)
  (:objects a b c d - block)
  (:init (on a b) (on b c) (ontable c) (ontable d) (handempty) (red c))
  (:goal (and (ok) (above d a))))
"""

TOGGLES = """
(define (domain toggles)
  (:requirements :adl :action-costs)
  (:types lamp)
  (:predicates (lit ?l - lamp) (linked ?a ?b - lamp))
  (:functions (total-cost) - number (effort ?l - lamp) - number)
  (:action flip :parameters (?l - lamp)
    :effect (and (when (lit ?l) (not (lit ?l))) (when (not (lit ?l)) (lit ?l))
                 (forall (?m - lamp) (when (and (linked ?l ?m) (lit ?m)) (not (lit ?m))))
                 (forall (?m - lamp) (when (and (linked ?l ?m) (not (lit ?m))) (lit ?m)))
                 (increase (total-cost) (effort ?l)))))
"""
TOGGLES_P = """
(define (problem g1) (:domain toggles)
  (:objects a b c d - lamp)
  (:init (lit a) (linked a b) (linked b c) (linked c d) (linked d a)
         (= (effort a) 9) (= (effort b) 1) (= (effort c) 2) (= (effort d) 5))
  (:goal (and (not (lit a)) (lit b) (not (lit c)) (not (lit d))))
  (:metric minimize (total-cost)))
"""

EMPTY = """
(define (domain empty)
  (:requirements :adl)
  (:types thing ghost)
  (:constants t1 - thing)
  (:predicates (done) (seen ?g - ghost) (p ?t - thing))
  (:action a :parameters () :precondition (forall (?g - ghost) (seen ?g)) :effect (done))
  (:action b :parameters () :precondition (exists (?g - ghost) (seen ?g))
     :effect (and (done) (p t1))))
"""
EMPTY_P = """
(define (problem e1) (:domain empty)
  (:init) (:goal (and (done) (forall (?t - thing) (not (p ?t))))))
"""

CASES = {
    "briefcase": (BRIEFCASE, BRIEFCASE_P),
    "doors-exists-goal": (DOORS, DOORS_P),
    "doors-forall-goal": (DOORS, DOORS_P2),
    "towers-derived": (TOWERS, TOWERS_P),
    "toggles-interacting-effects": (TOGGLES, TOGGLES_P),
    "empty-types": (EMPTY, EMPTY_P),
}


def _parse(case):
    dtext, ptext = CASES[case]
    domain = parse_domain(dtext, "d.pddl")
    return domain, parse_problem(ptext, "p.pddl", domain)


def _steps(result):
    return [(s.action, *s.args) for s in result.plan]


@pytest.mark.parametrize("case", CASES)
def test_optimal_cost_equals_the_reference(case):
    domain, problem = _parse(case)
    expected = Reference(domain, problem).optimal_cost()
    assert expected is not None
    result = solve(problem, domain, optimal=True)
    assert result.status is Status.SOLVED_OPTIMALLY
    assert result.cost == expected
    # LM-cut needs a STRIPS ground task (a forall goal expands to a conjunction):
    # ADL tasks get hmax, STRIPS ones the STRIPS policy (these small ones end in
    # its quick blind look).
    adl = instantiate(domain, problem).is_adl
    assert (result.config["heuristic"] == "hmax") == adl
    if adl:  # and the statistics say why no symmetry was used
        assert result.statistics["symmetry_note"] == "not used: ADL task (STRIPS only)"
    ucs = solve(problem, domain, search="ucs")
    assert ucs.cost == expected


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("config", [
    {}, {"search": "gbfs", "heuristic": "hff"}, {"search": "lazy_gbfs", "heuristic": "hadd"},
    {"search": "astar", "heuristic": "hmax"}, {"search": "gbfs", "heuristic": "goalcount"},
    {"search": "bfs"}, {"search": "wastar", "heuristic": "hff"},
])
def test_every_plan_replays_in_the_reference(case, config):
    domain, problem = _parse(case)
    result = solve(problem, domain, **config)
    assert result.plan is not None, result.status
    valid, cost = Reference(domain, problem).run(_steps(result))
    assert valid, _steps(result)
    assert cost == result.cost
    from ocplan.validate.symbolic import validate_symbolic

    check = validate_symbolic(domain, problem, _steps(result))
    assert check.valid and check.cost == result.cost, check.message


def test_lmcut_on_an_adl_task_is_a_clear_error():
    domain, problem = _parse("briefcase")
    with pytest.raises(UnsupportedFeature, match="lmcut heuristic does not handle conditional"):
        solve(problem, domain, search="astar", heuristic="lmcut")


def test_unsolvable_adl_task_is_proven_unsolvable():
    domain, problem = _parse("empty-types")
    # Only b adds (p t1), and b needs a ghost: there are none.
    problem = problem.replace(goal=ast.Atom("p", (ast.Constant("t1"),)))
    assert solve(problem, domain).status is Status.UNSOLVABLE


def test_instantiation_report_counts_effects_and_axioms():
    domain, problem = _parse("towers-derived")
    stats = instantiate(domain, problem).stats.as_dict()
    assert stats["axioms"] > 0 and stats["derived_facts"] > 0
    domain, problem = _parse("briefcase")
    task = instantiate(domain, problem)
    assert task.stats.as_dict()["conditional_effects"] == sum(len(o.effects)
                                                              for o in task.operators) > 0


def test_existential_precondition_becomes_parameters_not_a_disjunction():
    domain, problem = _parse("doors-exists-goal")
    task = instantiate(domain, problem)
    go = [o for o in task.operators if o.name == "go"]
    # d2 and d3 are locked: one copy per fitting key (k1, k2) in the join.
    assert {o.args for o in go} >= {("d2", "r2", "r3"), ("d3", "r3", "r4")}
    assert task.stats.auxiliary_facts <= 1  # only the goal's (exists ... (not ...))


def test_strips_tasks_take_the_strips_path():
    domain, problem = _parse("briefcase")
    strips = domain.replace(schemas=tuple(s.replace(effects=()) for s in domain.schemas))
    task = instantiate(strips, problem.replace(goal=ast.Atom("at-b", (ast.Constant("office"),))))
    assert not task.is_adl and task.finish_step is None


# --- normalisation: equivalence on random formulas ------------------------------

OBJECTS = ("a", "b")
VARS = ("x", "y")


def _formula(draw, depth):
    kinds = ["atom", "eq"] + (["and", "or", "not", "imply", "exists", "forall"] if depth else [])
    kind = draw(st.sampled_from(kinds))
    term = st.sampled_from([ast.Variable(v) for v in VARS] + [ast.Constant(o) for o in OBJECTS])
    if kind == "atom":
        pred = draw(st.sampled_from(["p", "q", "r"]))
        if pred == "r":
            return ast.Atom("r")
        return ast.Atom(pred, (draw(term),))
    if kind == "eq":
        return ast.Atom("=", (draw(term), draw(term)))
    if kind in ("and", "or"):
        n = draw(st.integers(0, 3))
        parts = tuple(_formula(draw, depth - 1) for _ in range(n))
        return (ast.And if kind == "and" else ast.Or)(parts)
    if kind == "not":
        inner = _formula(draw, depth - 1)
        return ast.Not(inner) if isinstance(inner, ast.Atom) else ast.Negation(inner)
    if kind == "imply":
        return ast.Imply(_formula(draw, depth - 1), _formula(draw, depth - 1))
    var = draw(st.sampled_from(VARS))
    cls = ast.Exists if kind == "exists" else ast.ForAll
    return cls((ast.Parameter(var),), _formula(draw, depth - 1))


formulas = st.composite(lambda draw: _formula(draw, 3))()
states = st.frozensets(st.sampled_from([("p", "a"), ("p", "b"), ("q", "a"), ("q", "b"), ("r",)]))
bindings = st.fixed_dictionaries({v: st.sampled_from(OBJECTS) for v in VARS})


def _reference():
    domain = parse_domain("(define (domain f) (:predicates (p ?x) (q ?x) (r)))")
    problem = parse_problem("(define (problem f) (:domain f) (:objects a b) (:init) (:goal (r)))",
                            "p", domain)
    return Reference(domain, problem)


REF = _reference()


@settings(max_examples=300, deadline=None, derandomize=True)
@given(formulas, states, bindings)
def test_nnf_and_split_are_equivalent(formula, state, binding):
    truth = REF.holds(formula, state, binding)
    normal = nnf(formula)
    assert REF.holds(normal, state, binding) == truth
    disjuncts = split(formula, Fresh())

    def holds(conj):
        names = [p.name for p in conj.params]
        from itertools import product
        for vals in product(OBJECTS, repeat=len(names)):
            b = {**binding, **dict(zip(names, vals))}
            if all(REF.holds(c, state, b) for c in (*conj.literals, *conj.complex)):
                return True
        return False

    assert any(holds(c) for c in disjuncts) == truth


# --- the shared ADL benchmark copies, against the reference ---------------------

SMALL = ["miconic-simpleadl/p01", "miconic-simpleadl/p03", "miconic-fulladl/p02",
         "miconic-fulladl/p05", "schedule/p01", "philosophers/p01"]


@pytest.mark.parametrize("name", SMALL)
def test_benchmark_optimal_costs_equal_the_reference(adl_dir, name):
    folder, stem = name.split("/")
    from ocplan.pddl.parser import parse_domain_file, parse_problem_file

    domain = parse_domain_file(adl_dir / folder / "domain.pddl")
    problem = parse_problem_file(adl_dir / folder / f"{stem}.pddl", domain)
    ref = Reference(domain, problem)
    try:
        expected = ref.optimal_cost(max_states=20_000)
    except RuntimeError:
        expected = None  # too big for brute force: check validity only
    best = solve(problem, domain, optimal=True, time_limit=60)
    assert best.status is Status.SOLVED_OPTIMALLY
    if expected is not None:
        assert best.cost == expected
    default = solve(problem, domain)
    assert ref.run(_steps(default)) == (True, default.cost)
    assert ref.run(_steps(best)) == (True, best.cost)


def test_random_walks_agree_with_the_reference(adl_dir):
    """Successor states of ocplan's task equal the reference's along random walks."""
    rng = random.Random(7)
    for folder in ("miconic-fulladl", "schedule", "briefcase", "towers-derived"):
        if folder in CASES:
            domain, problem = _parse(folder)
        else:
            from ocplan.pddl.parser import parse_domain_file, parse_problem_file

            domain = parse_domain_file(adl_dir / folder / "domain.pddl")
            problem = parse_problem_file(adl_dir / folder / "p01.pddl", domain)
        task = instantiate(domain, problem)
        ref = Reference(domain, problem)
        fluent = set(range(task.n_facts)) - set(task.derived)
        atoms = {task.facts[f] for f in fluent}

        def real(state):
            return {task.facts[f] for f in fluent if state >> f & 1}

        s, rs = task.init, ref.initial()
        assert real(s) == rs & atoms
        for _ in range(15):
            ops = [o for o in range(len(task.operators)) if task.applicable(s, o)]
            labels = {(task.operators[o].name, *task.operators[o].args) for o in ops}
            ref_moves = {label: t for label, t, _ in ref.successors(rs)}
            assert labels == set(ref_moves)
            if not ops:
                break
            o = rng.choice(ops)
            s = task.apply(s, o)
            rs = ref_moves[(task.operators[o].name, *task.operators[o].args)]
            assert real(s) == rs & atoms


# One problem of each shared ADL domain: the default plan passes the validator
# (ocplan.validate.symbolic, which shares no code with instantiation).
FIRSTS = ["airport-adl/p01", "assembly/p01", "citycar-sat14-adl/p01", "maintenance-sat14-adl/p01",
          "miconic-fulladl/p01", "miconic-simpleadl/p01", "openstacks-sat08-adl/p01",
          "optical-telegraphs/p01", "philosophers/p01", "psr-middle/p01", "psr-middle/p02",
          "schedule/p01", "trucks/p01"]


@pytest.mark.parametrize("name", FIRSTS)
def test_benchmark_plans_pass_the_validator(adl_dir, name):
    from ocplan.pddl.parser import parse_domain_file, parse_problem_file
    from ocplan.validate.symbolic import validate_symbolic

    folder, stem = name.split("/")
    domain = parse_domain_file(adl_dir / folder / "domain.pddl")
    problem = parse_problem_file(adl_dir / folder / f"{stem}.pddl", domain)
    result = solve(problem, domain, time_limit=60)
    assert result.plan is not None, result.status
    check = validate_symbolic(domain, problem, _steps(result))
    assert check.valid, check.message
    assert check.cost == result.cost


@pytest.mark.parametrize("folder", ["airport-adl", "schedule", "psr-middle", "citycar-sat14-adl",
                                    "trucks"])
def test_interpreted_and_compiled_operator_builders_agree(adl_dir, ipc_dir, folder, monkeypatch):
    from ocplan.pddl.parser import parse_domain_file, parse_problem_file
    from ocplan.task import instantiate as module

    pairs = [(adl_dir / folder / "domain.pddl", adl_dir / folder / "p01.pddl"),
             (ipc_dir / "blocks" / "domain.pddl", ipc_dir / "blocks" / "p03.pddl")]
    for dfile, pfile in pairs:
        domain = parse_domain_file(dfile)
        problem = parse_problem_file(pfile, domain)
        monkeypatch.setattr(module, "COMPILE_BUILDER_AT", 0)
        compiled = module.instantiate(domain, problem)
        monkeypatch.setattr(module, "COMPILE_BUILDER_AT", 10 ** 9)
        interpreted = module.instantiate(domain, problem)
        assert compiled == interpreted
        assert compiled.operators == interpreted.operators


DIGEST = """
import hashlib, sys
from ocplan.pddl.parser import parse_domain_file, parse_problem_file
from ocplan.task.instantiate import instantiate
from ocplan.api import solve
h = hashlib.sha256()
for folder in sys.argv[2:]:
    d = parse_domain_file(f"{sys.argv[1]}/{folder}/domain.pddl")
    p = parse_problem_file(f"{sys.argv[1]}/{folder}/p02.pddl", d)
    t = instantiate(d, p)
    h.update(repr((t.facts, t.operators, t.axioms, t.init, t.goal)).encode())
    h.update(repr([str(s) for s in solve(p, d).plan]).encode())
print(h.hexdigest())
"""


def test_adl_tasks_and_plans_are_the_same_under_every_hash_seed(adl_dir):
    import os
    import subprocess
    import sys

    folders = ["airport-adl", "psr-middle", "schedule", "assembly", "trucks", "philosophers"]
    digests = set()
    for seed in ("0", "1", "4242"):
        out = subprocess.run([sys.executable, "-c", DIGEST, str(adl_dir), *folders],
                             env=dict(os.environ, PYTHONHASHSEED=seed), capture_output=True,
                             text=True, timeout=300)
        assert out.returncode == 0, out.stderr
        digests.add(out.stdout)
    assert len(digests) == 1
