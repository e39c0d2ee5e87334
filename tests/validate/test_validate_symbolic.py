"""The symbolic validator: VAL semantics on the AST, first failing step at atom level."""
import ast as pyast
import time
from pathlib import Path

import pytest

from ocplan.pddl import parse_domain, parse_problem, parse_domain_file, parse_problem_file
from ocplan.pddl.ast import And, Atom, Constant, Domain, Not, Parameter, Problem, Schema, TypeDef, Variable
from ocplan.pddl.plans import parse_plan, read_plan_file
from ocplan.validate import Reason, validate_plan, validate_symbolic

ROOT = Path(__file__).resolve().parents[2]
DOMAINS = ROOT / "domains"

TOY_DOMAIN = """
(define (domain toy)
  (:requirements :strips :typing :negative-preconditions :equality :action-costs)
  (:types vehicle place - object truck plane - vehicle city airport - place)
  (:constants hub - airport)
  (:predicates (at ?v - vehicle ?p - place) (closed ?p - place) (visited ?p - place))
  (:functions (total-cost) - number)
  (:action move
    :parameters (?v - truck ?from - place ?to - place)
    :precondition (and (at ?v ?from) (not (closed ?to)) (not (= ?from ?to)))
    :effect (and (not (at ?v ?from)) (at ?v ?to) (visited ?to) (increase (total-cost) 3)))
  (:action fly
    :parameters (?p - plane ?from - airport ?to - (either airport city))
    :precondition (and (at ?p ?from))
    :effect (and (not (at ?p ?from)) (at ?p ?to) (increase (total-cost) 10)))
  (:action refresh
    :parameters (?v - vehicle ?p - place)
    :precondition (at ?v ?p)
    :effect (and (not (at ?v ?p)) (at ?v ?p) (increase (total-cost) 1))))
"""
TOY_PROBLEM = """
(define (problem toy1) (:domain toy)
  (:objects t - truck pl - plane x y - city ap - airport)
  (:init (at t x) (at pl ap) (closed ap) (= (total-cost) 0))
  (:goal (and (at t y) (at pl hub) (not (closed y))))
  (:metric minimize (total-cost)))
"""


@pytest.fixture(scope="module")
def toy():
    d = parse_domain(TOY_DOMAIN, "toy.pddl")
    return d, parse_problem(TOY_PROBLEM, "toy1.pddl", d) if _takes_domain() else parse_problem(TOY_PROBLEM, "toy1.pddl")


def _takes_domain():
    import inspect
    return len(inspect.signature(parse_problem).parameters) >= 3


def check(toy, text):
    d, p = toy
    return validate_symbolic(d, p, parse_plan(text).steps)


def test_valid_plan_costs_summed(toy):
    r = check(toy, "(move t x y)\n(fly pl ap hub)\n(REFRESH t y)\n")
    assert r.valid and r.cost == 14 and r.steps_checked == 3


def test_without_metric_the_value_is_the_length(toy):
    d, p = toy
    r = validate_symbolic(d, p.replace(metric=None), parse_plan("(move t x y)\n(fly pl ap hub)").steps)
    assert r.valid and r.cost == 2


def test_negative_precondition_and_equality(toy):
    r = check(toy, "(move t x ap)")
    assert (r.reason, r.failed_step) == (Reason.INAPPLICABLE, 1)
    assert r.unsatisfied == ((("closed", "ap"), False),)
    assert r.unsatisfied_text() == ["(not (closed ap))"]
    r = check(toy, "(move t x x)")
    assert r.unsatisfied == ((("=", "x", "x"), False),)


def test_all_unsatisfied_atoms_listed(toy):
    r = check(toy, "(move t x y)\n(move t x ap)")
    assert r.failed_step == 2 and r.action == "(move t x ap)" and r.line == 2
    assert set(r.unsatisfied) == {(("at", "t", "x"), True), (("closed", "ap"), False)}


def test_types_hierarchy_either_and_constants(toy):
    assert check(toy, "(fly pl ap x)").reason is Reason.GOAL_NOT_REACHED   # city via either
    assert check(toy, "(fly pl hub x)").reason is Reason.INAPPLICABLE      # constant accepted
    r = check(toy, "(move pl ap x)")                                          # a plane is no truck
    assert r.reason is Reason.WRONG_TYPE and "truck" in r.message
    r = check(toy, "(fly pl x y)")
    assert r.reason is Reason.WRONG_TYPE and "airport" in r.message
    assert check(toy, "(refresh pl ap)").valid is False                      # supertype vehicle ok
    assert check(toy, "(refresh pl ap)").reason is Reason.GOAL_NOT_REACHED


def test_unknown_action_object_arity(toy):
    r = check(toy, "(move t x y)\n(teleport t y)")
    assert (r.reason, r.failed_step) == (Reason.UNKNOWN_ACTION, 2) and "teleport" in r.message
    r = check(toy, "(move t x nowhere)")
    assert r.reason is Reason.UNKNOWN_OBJECT and "nowhere" in r.message
    r = check(toy, "(move t x)")
    assert r.reason is Reason.WRONG_ARITY and "takes 3" in r.message


def test_add_after_delete(toy):
    # refresh deletes and adds (at t x): the add wins, so move still applies
    assert check(toy, "(refresh t x)\n(move t x y)\n(fly pl ap hub)").valid


def test_goal_failure_lists_each_missing_atom(toy):
    r = check(toy, "(move t x y)")
    assert r.reason is Reason.GOAL_NOT_REACHED and r.failed_step is None
    assert r.unsatisfied == ((("at", "pl", "hub"), True),)
    assert "(at pl hub)" in r.message


def test_ast_built_in_code():
    """The validator needs only the AST (no parser, no instantiation)."""
    v = Variable
    schema = Schema("push", (Parameter("x"), Parameter("y")),
                    And((Atom("at", (v("x"),)), Not(Atom("at", (v("y"),))))),
                    add=(Atom("at", (v("y"),)),), delete=(Atom("at", (v("x"),)),))
    dom = Domain("line", predicates=(), schemas=(schema,))
    prob = Problem("p", "line", objects=(Parameter("a"), Parameter("b"), Parameter("c")),
                   init=(Atom("at", (Constant("a"),)),), goal=Atom("at", (Constant("c"),)))
    assert validate_symbolic(dom, prob, [("push", "a", "b"), ("push", "b", "c")]).valid
    r = validate_symbolic(dom, prob, [("push", "a", "b"), ("push", "a", "c")])
    assert r.failed_step == 2 and r.unsatisfied == ((("at", "a"), True),)


def test_no_instantiation_imports():
    """validate/symbolic.py must not use ocplan.task or ocplan.search."""
    src = (ROOT / "ocplan" / "validate" / "symbolic.py").read_text()
    mods = set()
    for node in pyast.walk(pyast.parse(src)):
        if isinstance(node, pyast.ImportFrom) and node.module:
            mods.add(node.module)
        elif isinstance(node, pyast.Import):
            mods.update(a.name for a in node.names)
    assert not any(m.startswith(("ocplan.task", "ocplan.search")) for m in mods), mods


# ------------------------------------------------------------------ the paper's plans


@pytest.fixture(scope="module", params=["oc", "hybrid"])
def paper(request):
    enc = request.param
    d = parse_domain_file(str(DOMAINS / enc / "domain.pddl"))
    p = parse_problem_file(str(DOMAINS / enc / "paper-16.pddl"), d) if _takes_domain() else \
        parse_problem_file(str(DOMAINS / enc / "paper-16.pddl"))
    plan = read_plan_file(DOMAINS / enc / "paper-16.plan")
    return enc, d, p, list(plan.steps)


def test_paper_plan_valid(paper):
    enc, d, p, steps = paper
    r = validate_symbolic(d, p, steps)
    assert r.valid and r.cost == 16 and len(steps) == 16


def test_symbolic_check_is_fast(paper):
    enc, d, p, steps = paper
    best = min(_timed(lambda: validate_symbolic(d, p, steps)) for _ in range(5))
    assert best <= 0.050, f"{enc}: {best * 1000:.1f} ms"


def _timed(f):
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


def _retext(step, args):
    return step.replace(args=tuple(args), text="(" + " ".join([step.action, *args]) + ")")


def test_dropped_step(paper):
    enc, d, p, steps = paper
    r = validate_symbolic(d, p, steps[1:])          # place d without having picked it
    assert (r.reason, r.failed_step) == (Reason.INAPPLICABLE, 1)
    held = ("oc", "left", "d", "hand") if enc == "oc" else ("grasped", "d", "ocleft")
    assert (held, True) in r.unsatisfied
    r = validate_symbolic(d, p, steps[:-1])         # a never reaches b
    assert r.reason is Reason.GOAL_NOT_REACHED
    assert any(a[1:] == ("under", "a", "b") for a, _ in r.unsatisfied)


def test_swapped_steps(paper):
    enc, d, p, steps = paper
    s = list(steps)
    s[0], s[2] = s[2], s[0]            # pick c while d stands on it
    r = validate_symbolic(d, p, s)
    assert (r.reason, r.failed_step) == (Reason.INAPPLICABLE, 1)
    want = ("oc", "right", "c", "air") if enc == "oc" else ("clear", "c", "on")
    assert r.unsatisfied == ((want, True),)


def test_changed_argument(paper):
    enc, d, p, steps = paper
    s = list(steps)
    args = list(s[0].args)
    args[0] = "right" if enc == "oc" else "ocright"   # grasp d at the face touching c
    s[0] = _retext(s[0], args)
    r = validate_symbolic(d, p, s)
    assert (r.reason, r.failed_step) == (Reason.INAPPLICABLE, 1)
    want = ("oc", "right", "d", "air") if enc == "oc" else ("clear", "d", "ocright")
    assert r.unsatisfied == ((want, True),)
    s = list(steps)
    args = list(s[1].args)
    args[2] = "tabler"                                # put d where b stands
    s[1] = _retext(s[1], args)
    r = validate_symbolic(d, p, s)
    assert r.failed_step == 2
    want = ("oc", "on", "tabler", "air") if enc == "oc" else ("clear", "tabler", "on")
    assert (want, True) in r.unsatisfied


def test_report_text_is_val_like(paper):
    enc, d, p, steps = paper
    report = validate_plan(d, p, steps[1:])
    text = report.text()
    assert "Plan failed at step 1" in text and "Plan Repair Advice" in text and "(Set (" in text
    assert report.exit_code == 1
    assert "Plan valid" in validate_plan(d, p, steps).text()


def test_declared_cost_is_compared(toy):
    d, p = toy
    plan = parse_plan("(move t x y)\n(fly pl ap hub)\n; cost = 2 (unit cost)\n")
    r = validate_symbolic(d, p, plan.steps, plan.cost)
    assert r.valid and r.cost == 13
    assert r.warnings and "cost = 2" in r.warnings[0]
    assert not validate_symbolic(d, p, plan.steps, 13).warnings
