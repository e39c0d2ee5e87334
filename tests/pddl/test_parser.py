"""The PDDL front end: what it accepts, what it refuses and how it says so."""
import glob
import re

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ocplan.errors import (
    InputError,
    OcplanError,
    PDDLSemanticError,
    PDDLSyntaxError,
    UnsupportedFeature,
)
from ocplan.pddl import ast, parse_domain, parse_domain_file, parse_problem, parse_problem_file
from ocplan.pddl.writer import write_domain, write_problem

DOMAIN = """; a comment
(define (domain Tiny)
  (:requirements :strips :typing :negative-preconditions :equality :action-costs)
  (:types block table - surface surface)
  (:constants T1 - table)
  (:predicates (on ?x - block ?y - surface) (clear ?x - surface) (holding ?x - block)
               (handempty))
  (:functions (total-cost) - number)
  (:action PICK
    :parameters (?x - block ?y - surface)
    :precondition (and (on ?x ?y) (clear ?x) (handempty) (not (holding ?x)) (not (= ?x ?y)))
    :effect (and (holding ?x) (clear ?y) (not (on ?x ?y)) (not (handempty))
                 (increase (total-cost) 2)))
  (:action put
    :parameters (?x - block ?y - surface)
    :precondition (and (holding ?x) (clear ?y))
    :effect (and (on ?x ?y) (handempty) (not (holding ?x)) (not (clear ?y)))))
"""
PROBLEM = """(define (problem p1) (:domain tiny)
  (:objects a b - block)
  (:init (on a t1) (on b a) (clear b) (handempty) (= (total-cost) 0))
  (:goal (and (on a b) (not (holding a))))
  (:metric minimize (total-cost)))
"""


def test_parses_typed_domain_with_costs():
    d = parse_domain(DOMAIN, "tiny.pddl")
    assert d.name == "tiny"
    assert [s.name for s in d.schemas] == ["pick", "put"]
    pick = d.schema("pick")
    assert pick.cost == 2 and d.schema("put").cost == 0  # no increase under :action-costs
    assert ast.Not(ast.Atom("holding", (ast.Variable("x"),))) in ast.literals(pick.pre)
    assert d.supertypes()["block"] == ("block", "surface", "object")
    assert d.constants == (ast.Parameter("t1", ("table",)),)


def test_parses_problem_against_domain():
    d = parse_domain(DOMAIN, "tiny.pddl")
    p = parse_problem(PROBLEM, "p1.pddl", d)
    assert p.domain == "tiny" and p.metric == "minimize (total-cost)"
    assert ast.Atom("on", (ast.Constant("a"), ast.Constant("t1"))) in p.init
    assert len(p.init) == 4  # the (= (total-cost) 0) is not a fact


def _error(text, kind=OcplanError, problem=None):
    with pytest.raises(kind) as info:
        if problem is None:
            parse_domain(text, "d.pddl")
        else:
            parse_problem(problem, "p.pddl", parse_domain(text, "d.pddl"))
    msg = str(info.value)
    assert re.match(r"^[dp]\.pddl:\d+:\d+: error: ", msg), msg
    assert "\n" not in msg
    return msg


@pytest.mark.parametrize("old,new,kind,fragment,where", [
    ("(clear ?y))\n    :effect (and (on", "(clera ?y))\n    :effect (and (on", PDDLSemanticError,
     "undeclared predicate 'clera'", "d.pddl:16:37"),
    ("(holding ?x) (clear ?y))", "(holding ?x ?y) (clear ?y))", PDDLSemanticError,
     "takes 1 argument(s), got 2", "d.pddl:16:24"),
    ("(?x - block ?y - surface)\n    :precondition (and (holding", "(?x - blok ?y - surface)\n    "
     ":precondition (and (holding", PDDLSemanticError, "undeclared type 'blok'", "d.pddl:15:"),
    ("(clear ?x) (handempty) (not", "(clear ?z) (handempty) (not", PDDLSemanticError,
     "undeclared variable ?z", "d.pddl:11:42"),
    ("(handempty) (not (holding ?x))", "(handempty) (< (holding ?x) 1)", UnsupportedFeature,
     "numeric expression (< ...) needs :numeric-fluents", "d.pddl:11:58"),
    ("(increase (total-cost) 2)", "(increase (total-cost) (weight ?x))", PDDLSemanticError,
     "is not a number nor a declared function", "d.pddl:13:41"),
    ("(increase (total-cost) 2)", "(increase () 2)", PDDLSyntaxError,
     "expected (increase (total-cost) AMOUNT)", "d.pddl:13:18"),
    ("(increase (total-cost) 2)", "(increase (weight) 2)", PDDLSemanticError,
     "'(weight)' is not a declared function", "d.pddl:13:28"),
    ("(increase (total-cost) 2)", "(decrease (total-cost) 2)", UnsupportedFeature,
     "(decrease ...) changes a numeric fluent", "d.pddl:13:18"),
    ("(handempty))\n  (:functions", "(handempty)\n  (:functions", PDDLSyntaxError,
     "never closed", "d.pddl:"),
    ("(:action put", "(:actoin put", PDDLSyntaxError, "unknown section :actoin", "d.pddl:14:3"),
])
def test_domain_errors_say_where_and_what(old, new, kind, fragment, where):
    assert old in DOMAIN
    msg = _error(DOMAIN.replace(old, new, 1), kind)
    assert fragment in msg and msg.startswith(where), msg


@pytest.mark.parametrize("old,new,fragment", [
    ("(on b a)", "(on b c)", "undeclared object or constant 'c'"),
    ("(on b a)", "(on b a a)", "takes 2 argument(s), got 3"),
    ("(on b a)", "(on t1 a)", "type mismatch: 't1' is of type table"),
    ("a b - block", "a b - bloc", "undeclared type 'bloc'"),
    ("(:domain tiny)", "", "missing (:domain NAME)"),
])
def test_problem_errors_say_where_and_what(old, new, fragment):
    assert old in PROBLEM
    msg = _error(DOMAIN, problem=PROBLEM.replace(old, new, 1))
    assert fragment in msg, msg


def test_unbalanced_close_paren_points_at_it():
    with pytest.raises(PDDLSyntaxError, match=r"^x\.pddl:2:5: error: unexpected '\)'"):
        parse_domain("(define (domain d))\n    )", "x.pddl")


def test_missing_file_is_an_input_error(tmp_path):
    with pytest.raises(InputError, match="PDDL file not found"):
        parse_domain_file(tmp_path / "nope.pddl")


def test_question_mark_splits_words_like_real_planners():
    d = parse_domain("(define (domain d) (:predicates (p ?x)) (:action a :parameters (?x) "
                     ":precondition (p?x) :effect (not (p ?x))))")
    assert d.schemas[0].pre == ast.Atom("p", (ast.Variable("x"),))


def test_round_trip_tiny():
    d = parse_domain(DOMAIN)
    assert parse_domain(write_domain(d)) == d
    p = parse_problem(PROBLEM, "p", d)
    assert parse_problem(write_problem(p), "p", d) == p


def test_every_ipc_problem_parses_and_round_trips(ipc_dir):
    n = 0
    for dom_file in sorted(glob.glob(str(ipc_dir / "*" / "domain.pddl"))):
        d = parse_domain_file(dom_file)
        assert parse_domain(write_domain(d)) == d
        for prob_file in sorted(glob.glob(dom_file.replace("domain.pddl", "p*.pddl"))):
            p = parse_problem_file(prob_file, d)
            assert parse_problem(write_problem(p), "x", d) == p
            n += 1
    assert n == 98


# ---------------------------------------------------------------- property tests

@settings(max_examples=300, deadline=None)
@given(st.text(alphabet="()?-: ;\nabcdefinoprstuvwxyz=0123456789", max_size=200))
def test_no_text_crashes_the_domain_parser(text):
    try:
        parse_domain(text, "f")
    except OcplanError as e:
        assert str(e).startswith("f")


@settings(max_examples=300, deadline=None)
@given(st.integers(0, len(DOMAIN) - 1), st.integers(1, 12), st.sampled_from(["", "(", ")", "?", " - ", "x"]))
def test_no_edit_of_a_real_domain_crashes_the_parser(pos, length, insert):
    text = DOMAIN[:pos] + insert + DOMAIN[pos + length:]
    try:
        d = parse_domain(text, "f")
    except OcplanError as e:
        assert str(e).startswith("f:")
    else:
        assert parse_domain(write_domain(d)) == d


_names = st.sampled_from(["a", "b", "c", "d-1", "x_y"])


@st.composite
def problems(draw):
    objs = draw(st.lists(_names, min_size=1, max_size=4, unique=True))
    atoms = draw(st.lists(st.tuples(st.sampled_from(["p", "q"]), st.sampled_from(objs),
                                    st.sampled_from(objs)), max_size=6))
    goal = draw(st.lists(st.tuples(st.booleans(), st.sampled_from(objs), st.sampled_from(objs)),
                         min_size=1, max_size=3))
    init = " ".join(f"({p} {a} {b})" for p, a, b in atoms)
    goals = " ".join(f"(not (p {a} {b}))" if neg else f"(p {a} {b})" for neg, a, b in goal)
    return f"(define (problem r) (:domain d) (:objects {' '.join(objs)}) (:init {init}) " \
           f"(:goal (and {goals})))"


RANDOM_DOMAIN = parse_domain("(define (domain d) (:predicates (p ?x ?y) (q ?x ?y)))")


@settings(max_examples=200, deadline=None)
@given(problems())
def test_problem_round_trip(text):
    p = parse_problem(text, "r", RANDOM_DOMAIN)
    assert parse_problem(write_problem(p), "r", RANDOM_DOMAIN) == p


# --- requirements are declarations; constructs are refused where used -------------

def test_every_requirement_is_a_declaration_and_unknown_ones_warn():
    d = parse_domain("(define (domain d) (:requirements :adl :derived-predicates :fluents "
                     ":durative-actions :frobnicate) (:predicates (p)) "
                     "(:action a :effect (p)))", "d.pddl")
    assert d.schemas[0].add == (ast.Atom("p"),)
    assert d.warnings == ("d.pddl:1:87: warning: in domain 'd', :requirements: unknown "
                          "requirement :frobnicate (ignored)",)


def test_problem_naming_another_domain_warns():
    d = parse_domain("(define (domain d) (:predicates (p)))", "d.pddl")
    p = parse_problem("(define (problem x) (:domain other) (:goal (p)))", "p.pddl", d)
    assert p.warnings == ("p.pddl:1:21: warning: in problem 'x': the problem names domain "
                          "'other', but the domain is 'd'",)


@pytest.mark.parametrize("text,fragment,where", [
    ("(:durative-action a :parameters () :duration (= ?duration 1) :condition () :effect ())",
     ":durative-action is not supported", "d.pddl:1:55"),
    ("(:action a :effect (and (p) (assign (f) 2)))", "(assign ...) changes a numeric fluent",
     "d.pddl:1:83"),
    ("(:action a :precondition (> (f) 1) :effect (p))", "numeric expression (> ...)",
     "d.pddl:1:80"),
    ("(:action a :effect (probabilistic 0.5 (p)))", "(probabilistic ...) is not supported",
     "d.pddl:1:74"),
])
def test_unsupported_constructs_are_refused_where_used(text, fragment, where):
    with pytest.raises(UnsupportedFeature) as info:
        parse_domain("(define (domain d) (:predicates (p)) (:functions (f)) " + text + ")",
                     "d.pddl")
    assert fragment in str(info.value) and str(info.value).startswith(where), str(info.value)


def test_timed_initial_literal_is_refused_but_an_at_predicate_is_not():
    d = parse_domain("(define (domain d) (:predicates (at ?x) (p)))", "d.pddl")
    p = parse_problem("(define (problem x) (:domain d) (:objects a) (:init (at a)) "
                      "(:goal (at a)))", "p.pddl", d)
    assert p.init == (ast.Atom("at", (ast.Constant("a"),)),)
    assert parse_problem("(define (problem x) (:domain d) (:objects a) (:init (at a)) "
                         "(:goal (at a)))", "p.pddl").init == p.init
    with pytest.raises(UnsupportedFeature, match="timed initial literals"):
        parse_problem("(define (problem x) (:domain d) (:init (at 10 (p))) (:goal (p)))",
                      "p.pddl")


def test_adl_round_trip_and_structure():
    text = """(define (domain adl) (:requirements :adl :derived-predicates)
      (:types t) (:predicates (p ?x - t) (q ?x - t) (r) (d ?x - t))
      (:derived (d ?x - t) (or (p ?x) (exists (?y - t) (and (q ?y) (not (= ?x ?y))))))
      (:action a :parameters (?x - t)
        :precondition (and (imply (p ?x) (r)) (forall (?y - t) (not (and (p ?y) (q ?y)))))
        :effect (and (r) (forall (?y - t) (when (p ?y) (and (q ?y) (not (p ?y))))))))"""
    d = parse_domain(text, "d.pddl")
    (axiom,) = d.axioms
    assert isinstance(axiom.body, ast.Or)
    pre = d.schemas[0].pre
    assert isinstance(pre.parts[0], ast.Imply) and isinstance(pre.parts[1], ast.ForAll)
    assert isinstance(pre.parts[1].body, ast.Negation)
    (effect,) = d.schemas[0].effects
    assert [p.name for p in effect.params] == ["y"]
    assert effect.add == (ast.Atom("q", (ast.Variable("y"),)),)
    assert not d.is_strips()


def test_adl_benchmarks_round_trip_through_the_writer(adl_dir):
    from ocplan.pddl.parser import parse_domain_file, parse_problem_file
    from ocplan.pddl.writer import write_domain, write_problem

    for folder in sorted(p for p in adl_dir.iterdir() if p.is_dir()):
        domain = parse_domain_file(folder / "domain.pddl")
        again = parse_domain(write_domain(domain), "again.pddl")
        assert again == domain, folder.name
        problem = parse_problem_file(folder / "p01.pddl", domain)
        assert parse_problem(write_problem(problem), "again.pddl", again) == problem, folder.name


def test_the_init_fast_path_reads_what_the_general_path_reads(ipc_dir, monkeypatch):
    """Init facts read in one pass (``_Scope.init_fact``) are the atoms, spans,
    order and duplicates removal that ``_Scope.literal`` gives every fact when
    the fast path is switched off; on every shared IPC problem, and on one with
    duplicates, negative literals and a fact the fast path leaves to literal."""
    from ocplan.pddl import parser

    def init_with_spans(p):
        return [(a, a.span, tuple(t.span for t in a.args)) for a in p.init]

    extra = PROBLEM.replace("(:init", "(:init (not (on a b)) (clear a) (clear a)")
    fast = []
    for dom_file in sorted(glob.glob(str(ipc_dir / "*" / "domain.pddl"))):
        d = parse_domain_file(dom_file)
        for prob_file in sorted(glob.glob(dom_file.replace("domain.pddl", "p*.pddl")))[:2]:
            fast.append(init_with_spans(parse_problem_file(prob_file, d)))
    d = parse_domain(DOMAIN)
    fast.append(init_with_spans(parse_problem(extra, "x", d)))
    monkeypatch.setattr(parser._Scope, "init_fact", lambda self, node, derived: None)
    slow = []
    for dom_file in sorted(glob.glob(str(ipc_dir / "*" / "domain.pddl"))):
        dd = parse_domain_file(dom_file)
        for prob_file in sorted(glob.glob(dom_file.replace("domain.pddl", "p*.pddl")))[:2]:
            slow.append(init_with_spans(parse_problem_file(prob_file, dd)))
    slow.append(init_with_spans(parse_problem(extra, "x", d)))
    assert fast == slow
    assert sum(map(len, fast)) > 1000
    assert [a for a, _, _ in fast[-1]].count(ast.Atom("clear", (ast.Constant("a"),))) == 1
