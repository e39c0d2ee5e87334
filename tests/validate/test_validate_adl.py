"""The symbolic validator on ADL: formulas, conditional and universal effects,
derived predicates, costs from numeric functions, ADL goals; VAL's semantics."""
import time

import pytest
from click.testing import CliRunner

from ocplan.errors import OcplanError
from ocplan.pddl import parse_domain, parse_problem
from ocplan.pddl.plans import parse_plan
from ocplan.validate import Reason, validate_symbolic
from ocplan.validate.command import validate_command
from ocplan.validate.symbolic import SymbolicValidator


def load(domain_text, problem_text):
    d = parse_domain(domain_text, "domain.pddl")
    return d, parse_problem(problem_text, "problem.pddl", d)


def check(task, plan_text):
    d, p = task
    return validate_symbolic(d, p, parse_plan(plan_text).steps)


# ------------------------------------------------------------------ formulas in preconditions

FORMULAS = """
(define (domain formulas)
  (:requirements :adl)
  (:types block color ghost)
  (:constants green - color)
  (:predicates (red ?x - block) (blue ?x - block) (clear ?x - block) (marked ?x - block)
               (has ?b - block ?c - color) (haunted ?g - ghost) (done))
  (:action need-or :parameters (?x - block)
    :precondition (or (red ?x) (blue ?x)) :effect (marked ?x))
  (:action need-imply :parameters (?x - block)
    :precondition (imply (red ?x) (clear ?x)) :effect (marked ?x))
  (:action need-exists :parameters ()
    :precondition (exists (?b - block) (and (red ?b) (clear ?b))) :effect (done))
  (:action need-forall :parameters ()
    :precondition (forall (?b - block) (imply (marked ?b) (clear ?b))) :effect (done))
  (:action need-nested :parameters ()
    :precondition (forall (?b - block) (exists (?c - color) (has ?b ?c))) :effect (done))
  (:action need-not-both :parameters (?x - block)
    :precondition (and (clear ?x) (not (and (red ?x) (blue ?x)))) :effect (marked ?x))
  (:action ghost-forall :parameters ()
    :precondition (forall (?g - ghost) (haunted ?g)) :effect (done))
  (:action ghost-exists :parameters ()
    :precondition (exists (?g - ghost) (not (haunted ?g))) :effect (done)))
"""
FORMULAS_P = """
(define (problem f1) (:domain formulas)
  (:objects a b c - block pink - color)
  (:init (red a) (clear a) (blue b) (red c) (blue c) (clear c) (has a green) (has b pink))
  (:goal (done)))
"""


@pytest.fixture(scope="module")
def formulas():
    return load(FORMULAS, FORMULAS_P)


def test_or_imply_exists(formulas):
    assert check(formulas, "(need-or a)\n(need-or b)\n(need-imply a)\n(need-imply b)\n(need-exists)").valid
    r = check(formulas, "(need-exists)\n(need-imply c)\n(need-or a)\n(need-imply a)")
    assert r.valid and r.cost == 4


def test_or_fails_with_the_whole_ground_or(formulas):
    d, p = formulas
    p2 = p.replace(init=tuple(a for a in p.init if a.predicate != "red"))
    r = validate_symbolic(d, p2, parse_plan("(need-or b)\n(need-or a)").steps)
    assert (r.valid, r.failed_step, r.reason) == (False, 2, Reason.INAPPLICABLE)
    assert [c.text for c in r.conditions] == ["(or (red a) (blue a))"] and r.unsatisfied == ()
    assert r.unsatisfied_text() == ["(or (red a) (blue a))"]
    assert "unsatisfied precondition: (or (red a) (blue a))" in r.message


def test_imply_and_exists_fail(formulas):
    d, p = formulas
    p2 = p.replace(init=tuple(a for a in p.init if a.predicate != "clear"))
    r = validate_symbolic(d, p2, parse_plan("(need-imply b)\n(need-imply a)").steps)
    assert r.failed_step == 2 and str(r.conditions[0]) == "(imply (red a) (clear a))"
    r = validate_symbolic(d, p2, parse_plan("(need-exists)").steps)
    assert r.failed_step == 1
    assert str(r.conditions[0]) == "(exists (?b - block) (and (red ?b) (clear ?b)))"


def test_forall_reports_the_failing_instances_with_their_binding(formulas):
    # marking b (not clear) breaks the forall's instance for b only
    r = check(formulas, "(need-or a)\n(need-forall)\n(need-or b)\n(need-forall)")
    assert (r.valid, r.failed_step, r.steps_checked) == (False, 4, 3)
    assert len(r.conditions) == 1
    cond = r.conditions[0]
    assert (cond.text, cond.binding) == ("(imply (marked b) (clear b))", (("b", "b"),))
    assert str(cond) == "(imply (marked b) (clear b)) [?b = b]"
    assert "step 4 (need-forall): unsatisfied precondition: (imply (marked b) (clear b)) [?b = b]" in r.message


def test_nested_quantifiers_range_over_constants(formulas):
    r = check(formulas, "(need-nested)")
    # a has the domain constant green, b has pink, c has none
    assert r.failed_step == 1
    assert [str(c) for c in r.conditions] == ["(exists (?c - color) (has c ?c)) [?b = c]"]
    d, p = formulas
    from ocplan.pddl.ast import Atom, Constant
    p2 = p.replace(init=(*p.init, Atom("has", (Constant("c"), Constant("green")))))
    assert validate_symbolic(d, p2, parse_plan("(need-nested)").steps).valid


def test_negated_formula(formulas):
    r = check(formulas, "(need-not-both a)\n(need-not-both c)")
    assert r.failed_step == 2 and [c.text for c in r.conditions] == ["(not (and (red c) (blue c)))"]


def test_quantifier_over_an_empty_type(formulas):
    assert check(formulas, "(ghost-forall)").valid
    r = check(formulas, "(ghost-exists)")
    assert r.failed_step == 1 and r.conditions[0].text == "(exists (?g - ghost) (not (haunted ?g)))"


def test_atoms_in_a_compound_precondition_are_listed_as_literals(formulas):
    r = check(formulas, "(need-not-both b)")
    assert r.unsatisfied == ((("clear", "b"), True),) and r.conditions == ()
    assert r.unsatisfied_text() == ["(clear b)"]


# ------------------------------------------------------------------ conditional and universal effects

SWITCHES = """
(define (domain switches)
  (:requirements :adl)
  (:types lamp)
  (:predicates (on ?l - lamp) (was-on ?l - lamp) (wired ?l - lamp) (lit ?l - lamp) (blown))
  (:action toggle :parameters (?l - lamp)
    :precondition (wired ?l)
    :effect (and (when (on ?l) (not (on ?l))) (when (not (on ?l)) (on ?l))))
  (:action reset :parameters ()
    :effect (forall (?l - lamp) (when (on ?l) (and (not (on ?l)) (was-on ?l)))))
  (:action flip-all :parameters ()
    :effect (forall (?l - lamp) (and (when (on ?l) (not (on ?l))) (when (not (on ?l)) (on ?l)))))
  (:action relight :parameters (?l - lamp)
    :effect (and (not (on ?l)) (when (lit ?l) (on ?l))))
  (:action keep :parameters (?l - lamp)
    :effect (and (on ?l) (when (on ?l) (not (on ?l)))))
  (:action wire-all :parameters ()
    :effect (forall (?l - lamp) (wired ?l))))
"""
SWITCHES_P = """
(define (problem s1) (:domain switches)
  (:objects l1 l2 l3 - lamp)
  (:init (on l1) (wired l1) (lit l2))
  (:goal (and (on l2) (not (on l1)))))
"""


@pytest.fixture(scope="module")
def switches():
    return load(SWITCHES, SWITCHES_P)


def states(task, plan_text):
    d, p = task
    return SymbolicValidator(d, p).states(parse_plan(plan_text).steps)


def on(state):
    return sorted(a[1] for a in state if a[0] == "on")


def test_effect_conditions_are_read_before_the_step(switches):
    # toggle deletes (on l1), which the second effect's condition reads: l1 goes off, not back on
    s = states(switches, "(toggle l1)\n(toggle l1)")
    assert [on(x) for x in s] == [["l1"], [], ["l1"]]


def test_universal_effects(switches):
    s = states(switches, "(reset)")[-1]
    assert on(s) == [] and sorted(a[1] for a in s if a[0] == "was-on") == ["l1"]
    s = states(switches, "(flip-all)")[-1]
    assert on(s) == ["l2", "l3"]
    s = states(switches, "(wire-all)\n(toggle l3)")[-1]
    assert on(s) == ["l1", "l3"]


def test_deletes_then_adds_across_effects(switches):
    # unconditional delete, conditional add: l2 is lit so it ends on; l3 is not
    s = states(switches, "(relight l2)\n(relight l3)")[-1]
    assert on(s) == ["l1", "l2"]
    # unconditional add, conditional delete of the same atom: the add wins
    s = states(switches, "(keep l1)\n(keep l3)")[-1]
    assert on(s) == ["l1", "l3"]


def test_goal_after_conditional_effects(switches):
    r = check(switches, "(flip-all)")
    assert r.valid and r.cost == 1
    r = check(switches, "(reset)")
    assert r.reason is Reason.GOAL_NOT_REACHED and r.unsatisfied == ((("on", "l2"), True),)
    r = check(switches, "(toggle l2)")
    assert (r.failed_step, r.unsatisfied) == (1, ((("wired", "l2"), True),))


# ------------------------------------------------------------------ derived predicates

TOWER = """
(define (domain tower)
  (:requirements :adl :derived-predicates)
  (:types block)
  (:constants table - block)
  (:predicates (on ?x - block ?y - block) (above ?x - block ?y - block) (free ?x - block)
               (grounded ?x - block) (held ?x - block))
  (:derived (above ?x - block ?y - block)
     (or (on ?x ?y) (exists (?z - block) (and (on ?x ?z) (above ?z ?y)))))
  (:derived (free ?x - block) (not (exists (?y - block) (above ?y ?x))))
  (:derived (grounded ?x - block) (and (not (free ?x)) (above ?x table)))
  (:action take :parameters (?x - block ?y - block)
    :precondition (and (free ?x) (on ?x ?y) (not (= ?x table)))
    :effect (and (not (on ?x ?y)) (held ?x)))
  (:action put :parameters (?x - block ?y - block)
    :precondition (and (held ?x) (free ?y) (not (= ?x ?y)))
    :effect (and (not (held ?x)) (on ?x ?y))))
"""
TOWER_P = """
(define (problem t1) (:domain tower)
  (:objects a b c d - block)
  (:init (on a table) (on b a) (on c b) (on d table))
  (:goal (and (forall (?x - block) (imply (and (not (= ?x table)) (not (= ?x d))) (above ?x d)))
              (exists (?x - block) (grounded ?x)))))
"""


@pytest.fixture(scope="module")
def tower():
    return load(TOWER, TOWER_P)


def test_recursive_derived_predicate(tower):
    d, p = tower
    v = SymbolicValidator(d, p)
    view = v.with_derived(set(v.init))
    above = sorted(a[1:] for a in view if a[0] == "above")
    assert above == [("a", "table"), ("b", "a"), ("b", "table"), ("c", "a"), ("c", "b"), ("c", "table"),
                     ("d", "table")]
    assert sorted(a[1] for a in view if a[0] == "free") == ["c", "d"]          # negation, stratum 2
    assert sorted(a[1] for a in view if a[0] == "grounded") == ["a", "b"]      # stratum 3


def test_derived_precondition_fails_at_the_right_step(tower):
    r = check(tower, "(take c b)\n(take a table)")
    assert (r.failed_step, r.reason) == (2, Reason.INAPPLICABLE)
    assert r.unsatisfied == ((("free", "a"), True),)


def test_derived_goal_with_forall(tower):
    plan = "(take c b)\n(put c d)\n(take b a)\n(put b c)\n(take a table)\n(put a b)"
    r = check(tower, plan)
    assert r.valid and r.cost == 6
    # stop one tower too early: a is not above d, the failing instance is named
    r = check(tower, "(take c b)\n(put c d)\n(take b a)\n(put b c)")
    assert r.reason is Reason.GOAL_NOT_REACHED
    want = "(imply (and (not (= a table)) (not (= a d))) (above a d)) [?x = a]"
    assert [str(c) for c in r.conditions] == [want]
    assert "the goal is not satisfied after 4 steps: " + want in r.message


def test_non_stratifiable_rules_are_refused():
    dom = """(define (domain loop) (:requirements :adl :derived-predicates)
      (:predicates (p ?x) (q ?x) (r ?x))
      (:derived (p ?x) (and (r ?x) (not (q ?x))))
      (:derived (q ?x) (p ?x))
      (:action noop :parameters () :precondition (and) :effect (and)))"""
    prob = "(define (problem l1) (:domain loop) (:objects o) (:init (r o)) (:goal (and)))"
    d, p = load(dom, prob)
    with pytest.raises(OcplanError, match="cannot be stratified"):
        SymbolicValidator(d, p)


def test_positive_recursion_between_predicates_is_one_stratum():
    dom = """(define (domain mutual) (:requirements :adl :derived-predicates)
      (:predicates (edge ?x ?y) (even ?x) (odd ?x) (start ?x))
      (:derived (even ?x) (or (start ?x) (exists (?y) (and (edge ?y ?x) (odd ?y)))))
      (:derived (odd ?x) (exists (?y) (and (edge ?y ?x) (even ?y))))
      (:action noop :parameters () :precondition (and) :effect (and)))"""
    prob = """(define (problem m1) (:domain mutual) (:objects n0 n1 n2 n3)
      (:init (start n0) (edge n0 n1) (edge n1 n2) (edge n2 n3)) (:goal (and (odd n3) (not (odd n2)))))"""
    d, p = load(dom, prob)
    assert validate_symbolic(d, p, []).valid


# ------------------------------------------------------------------ costs from a numeric function

ROADS = """
(define (domain roads)
  (:requirements :typing :action-costs)
  (:types place)
  (:predicates (at ?p - place) (road ?a - place ?b - place))
  (:functions (road-length ?a - place ?b - place) - number (total-cost) - number)
  (:action drive :parameters (?a - place ?b - place)
    :precondition (and (at ?a) (road ?a ?b))
    :effect (and (not (at ?a)) (at ?b) (increase (total-cost) (road-length ?a ?b)))))
"""
ROADS_P = """
(define (problem r1) (:domain roads)
  (:objects x y z - place)
  (:init (at x) (road x y) (road y z) (road z x) (= (road-length x y) 7) (= (road-length y z) 5)
         (= (total-cost) 0))
  (:goal (at z))
  (:metric minimize (total-cost)))
"""


def test_costs_from_a_numeric_function():
    r = check(load(ROADS, ROADS_P), "(drive x y)\n(drive y z)")
    assert r.valid and r.cost == 12


def test_missing_function_value_is_a_step_error():
    r = check(load(ROADS, ROADS_P), "(drive x y)\n(drive y z)\n(drive z x)")
    assert (r.valid, r.failed_step, r.reason, r.cost) == (False, 3, Reason.UNDEFINED_VALUE, 12)
    assert "(road-length z x) has no value" in r.message


# ------------------------------------------------------------------ the command line

def test_cli_prints_the_failing_step_val_style(tmp_path):
    (tmp_path / "domain.pddl").write_text(FORMULAS)
    (tmp_path / "p.pddl").write_text(FORMULAS_P)
    good = tmp_path / "good.plan"
    good.write_text("(need-or a)\n(need-exists)\n")
    bad = tmp_path / "bad.plan"
    bad.write_text("(need-or a)\n(need-forall)\n(need-or b)\n(need-forall)\n")
    args = ["--domain", str(tmp_path / "domain.pddl"), "--problem", str(tmp_path / "p.pddl")]
    r = CliRunner().invoke(validate_command, [str(good), *args])
    assert r.exit_code == 0 and "Plan valid" in r.output, r.output
    r = CliRunner().invoke(validate_command, [str(bad), *args])
    assert r.exit_code == 1, r.output
    assert "Plan failed at step 4 (line 4): (need-forall)" in r.output
    assert "(Make (imply (marked b) (clear b)) [?b = b] true)" in r.output
    r = CliRunner().invoke(validate_command, [str(bad), *args, "--json"])
    assert r.exit_code == 1 and '"unsatisfied": ["(imply (marked b) (clear b)) [?b = b]"]' in r.output


# ------------------------------------------------------------------ IPC domains with derived predicates
# plans by Fast Downward (lama-first) on the copies in tests/data/adl

PSR_P01 = "(wait )\n(open sd11)\n(open sd7)\n(close sd3)\n"
PHILOSOPHERS_P01 = """
(activate-trans philosopher-0 philosopher forks--pid-wfork state-1 state-6)
(activate-trans philosopher-1 philosopher forks--pid-wfork state-1 state-6)
(queue-write philosopher-1 forks--pid-wfork forks-1- fork)
(advance-empty-queue-tail forks-1- queue-1 qs-0 qs-0 fork empty zero one)
(perform-trans philosopher-1 philosopher forks--pid-wfork state-1 state-6)
(activate-trans philosopher-1 philosopher forks--pid-rfork state-6 state-3)
(queue-read philosopher-1 forks--pid-rfork forks-1- fork)
(advance-queue-head forks-1- queue-1 qs-0 qs-0 fork one zero)
(perform-trans philosopher-1 philosopher forks--pid-rfork state-6 state-3)
(queue-write philosopher-0 forks--pid-wfork forks-0- fork)
(advance-empty-queue-tail forks-0- queue-1 qs-0 qs-0 fork empty zero one)
(perform-trans philosopher-0 philosopher forks--pid-wfork state-1 state-6)
(activate-trans philosopher-0 philosopher forks--pid-rfork state-6 state-3)
(queue-read philosopher-0 forks--pid-rfork forks-0- fork)
(advance-queue-head forks-0- queue-1 qs-0 qs-0 fork one zero)
(perform-trans philosopher-0 philosopher forks--pid-rfork state-6 state-3)
(activate-trans philosopher-0 philosopher forks-__-pidp1__2_-rfork state-3 state-4)
(activate-trans philosopher-1 philosopher forks-__-pidp1__2_-rfork state-3 state-4)
"""


def _bench(adl_dir, domain, problem):
    from ocplan.pddl import parse_domain_file, parse_problem_file

    d = parse_domain_file(str(adl_dir / domain / "domain.pddl"))
    return d, parse_problem_file(str(adl_dir / domain / problem), d)


@pytest.mark.parametrize("domain, plan, length", [("psr-middle", PSR_P01, 4),
                                                   ("philosophers", PHILOSOPHERS_P01, 18)])
def test_fast_downward_plans_with_derived_predicates(adl_dir, domain, plan, length):
    task = _bench(adl_dir, domain, "p01.pddl")
    t = time.perf_counter()
    r = check(task, plan)
    assert r.valid and r.cost == length, r.message
    assert time.perf_counter() - t < 2.0
    lines = [ln for ln in plan.splitlines() if ln.strip()]
    r = check(task, "\n".join(lines[:-1]))     # the last step is needed
    assert r.reason is Reason.GOAL_NOT_REACHED


def test_psr_forall_over_a_derived_predicate(adl_dir):
    # the breaker cb2 is affected (derived) until (wait) opens it: open's
    # (forall (?b - device) (not (affected ?b))) fails on that instance
    task = _bench(adl_dir, "psr-middle", "p01.pddl")
    r = check(task, "(open sd11)")
    assert (r.failed_step, r.unsatisfied) == (1, ((("affected", "cb2"), False),))
    assert r.message == "step 1 (open sd11): unsatisfied precondition: (not (affected cb2))"
    r = check(task, "(wait )\n(wait )")      # wait needs (exists (?b - device) (affected ?b))
    assert r.failed_step == 2 and [str(c) for c in r.conditions] == ["(exists (?b - device) (affected ?b))"]
