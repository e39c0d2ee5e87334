"""ocplan.records: immutable value classes declared without dataclasses."""
from __future__ import annotations

import copy
import pickle
import subprocess
import sys

import pytest

from ocplan.errors import Span
from ocplan.pddl import ast
from ocplan.pddl.parser import parse_domain
from ocplan.records import FrozenError, Record, field, fields, replace
from ocplan.task.strips import GroundTask, Operator


class Point(Record):
    x: int
    y: int = 0
    label: str = field(default="", compare=False, repr=False)


class Wide(Record):  # more fields than the __init__ templates cover
    f0: int
    f1: int
    f2: int
    f3: int
    f4: int
    f5: int
    f6: int
    f7: int
    f8: int = 8
    f9: int = 9


def test_construction_positional_keyword_and_defaults():
    p = Point(1, 2, "a")
    assert (p.x, p.y, p.label) == (1, 2, "a")
    q = Point(y=5, x=4)
    assert (q.x, q.y, q.label) == (4, 5, "")
    assert Point(3).y == 0
    assert fields(p) == fields(Point) == ("x", "y", "label")


def test_wrong_arguments_are_type_errors():
    with pytest.raises(TypeError, match="x"):
        Point()
    with pytest.raises(TypeError):
        Point(1, 2, "a", 4)
    with pytest.raises(TypeError, match="z"):
        Point(1, z=3)
    with pytest.raises(TypeError, match="multiple values"):
        Point(1, x=1)


def test_many_fields_use_the_generic_init():
    w = Wide(0, 1, 2, 3, 4, 5, 6, 7)
    assert [getattr(w, f) for f in fields(w)] == list(range(10))
    assert Wide(*range(8), f9=90).f9 == 90
    assert Wide(f0=0, f1=1, f2=2, f3=3, f4=4, f5=5, f6=6, f7=7, f8=80) == Wide(*range(8), 80)
    with pytest.raises(TypeError, match="f7"):
        Wide(0, 1, 2, 3, 4, 5, 6)
    with pytest.raises(TypeError, match="multiple values"):
        Wide(*range(8), f0=1)
    with pytest.raises(TypeError, match="unexpected"):
        Wide(*range(8), bogus=1)
    with pytest.raises(TypeError):
        Wide(*range(11))
    # ten compared fields: == and hash of the base class
    assert Wide(*range(10)) == Wide(*range(10)) and Wide(*range(10)) != Wide(*range(9), 0)
    assert hash(Wide(*range(10))) == hash(Wide(*range(10)))


def test_equality_and_hash_skip_uncompared_fields_and_need_the_same_class():
    assert Point(1, 2, "a") == Point(1, 2, "b")
    assert hash(Point(1, 2, "a")) == hash(Point(1, 2, "b"))
    assert Point(1, 2) != Point(2, 1)
    assert len({Point(1), Point(1, 0, "x"), Point(2)}) == 2
    # Same field values, different classes: not equal (a tuple would say equal).
    assert ast.Variable("x") != ast.Constant("x")
    assert Point(1, 2) != (1, 2)


def test_repr_hides_fields_marked_repr_false():
    assert repr(Point(1, 2, "secret")) == "Point(x=1, y=2)"
    assert repr(ast.Atom("on", (ast.Constant("a"),), Span("f", 1, 2))) == \
        "Atom(predicate='on', args=(Constant(name='a'),))"


def test_records_are_immutable():
    p = Point(1)
    with pytest.raises(FrozenError):
        p.x = 2
    with pytest.raises(AttributeError):  # FrozenError is an AttributeError
        del p.y
    with pytest.raises(AttributeError):
        p.other = 1  # no __dict__ either
    assert p.x == 1


def test_replace_copies_with_changes():
    p = Point(1, 2, "a")
    q = p.replace(y=7)
    assert (q.x, q.y, q.label) == (1, 7, "a") and p.y == 2
    assert replace(p, x=0) == Point(0, 2)
    with pytest.raises(TypeError):
        p.replace(z=1)


def test_pickle_and_copy_round_trip():
    a = ast.Atom("on", (ast.Variable("x"), ast.Constant("b")), Span("f", 3, 4))
    for b in (pickle.loads(pickle.dumps(a)), copy.copy(a), copy.deepcopy(a)):
        assert b == a and b.span == a.span
    w = Wide(*range(10))
    assert pickle.loads(pickle.dumps(w)) == w


def test_match_args_allow_pattern_matching():
    match ast.Not(ast.Atom("clear", ())):
        case ast.Not(ast.Atom(pred)):
            assert pred == "clear"
        case _:
            pytest.fail("no match")


def test_bad_declarations_are_refused():
    with pytest.raises(TypeError, match="default"):
        class Bad(Record):
            a: int = 1
            b: int

    with pytest.raises(TypeError, match="extend"):
        class Sub(Point):
            z: int = 0

    with pytest.raises(TypeError, match="field name"):
        class Clash(Record):
            replace: int


def test_parsed_tree_equals_the_tree_built_in_code():
    dom = parse_domain("(define (domain d) (:predicates (p ?x)) "
                       "(:action a :parameters (?x) :precondition (p ?x) :effect (not (p ?x))))")
    s = dom.schema("a")
    assert s.pre == ast.Atom("p", (ast.Variable("x"),))
    assert s.pre.span is not None and s.delete == (ast.Atom("p", (ast.Variable("x"),)),)
    cheap = dom.replace(schemas=tuple(x.replace(cost=5) for x in dom.schemas))
    assert cheap.schemas[0].cost == 5 and dom.schemas[0].cost == 1


def test_ground_task_replace_derives_its_masks_again():
    op = Operator("a", (), (0,), (), (1,), (0,))
    task = GroundTask((("p",), ("q",)), (op,), init=0b01, goal=(1,), stats="s")
    assert task.pre_mask == [0b01] and task.goal_mask == 0b10
    other = task.replace(init=0b10, goal=(0,))
    assert other.init == 0b10 and other.goal_mask == 0b01 and other.stats == "s"
    assert other.add_mask == task.add_mask and task.init == 0b01
    assert task == task.replace() and hash(task) == hash(task.replace(stats=None))
    with pytest.raises(FrozenError):
        task.init = 3


def test_default_solve_imports_no_dataclasses(tmp_path):
    """Start-up guard: a dataclass costs ~0.5-1 ms at import; the solve path
    uses ocplan.records instead."""
    dom = tmp_path / "domain.pddl"
    dom.write_text("(define (domain d) (:predicates (p)) (:action a :effect (p)))")
    prob = tmp_path / "p.pddl"
    prob.write_text("(define (problem q) (:domain d) (:goal (p)))")
    code = ("import sys\nfrom ocplan.entry import main\n"
            "try:\n    main(sys.argv[1:])\nexcept SystemExit as e:\n    assert not e.code, e.code\n"
            "print('dataclasses' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code, "solve", str(prob), "--domain", str(dom),
                          "--quiet"], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == "False", \
        "a module on the solve path imports dataclasses (use ocplan.records)"


def test_default_solve_imports_no_pathlib(tmp_path):
    """Start-up guard: pathlib (with urllib.parse and ipaddress, ~3 ms) is not
    needed to solve a problem whose domain lies beside it and write its plan.
    (An editable install's import finder loads pathlib before ocplan runs.)"""
    (tmp_path / "domain.pddl").write_text(
        "(define (domain d) (:predicates (p)) (:action a :effect (p)))")
    prob = tmp_path / "p.pddl"
    prob.write_text("(define (problem q) (:domain d) (:goal (p)))")
    code = ("import sys\nbefore = 'pathlib' in sys.modules\nfrom ocplan.entry import main\n"
            "try:\n    main(sys.argv[1:])\nexcept SystemExit as e:\n    assert not e.code, e.code\n"
            "print(before or 'pathlib' not in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code, "solve", str(prob), "--quiet",
                          "--plan-file", str(tmp_path / "p.plan")],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == "True", "the solve path imports pathlib"
    assert (tmp_path / "p.plan").read_text().splitlines()[-2:] == ["(a)", "; cost = 1 (unit cost)"]
