"""ocplan.model: docs/modelling.md runs as written; mistakes are reported by the
call that made them."""
import re
import sys
import traceback
from pathlib import Path

import pytest

from ocplan.errors import InputError
from ocplan.model import DomainBuilder, eq, exists, forall, imply, when
from ocplan.pddl import ast
from ocplan.pddl.parser import parse_domain, parse_problem

ROOT = Path(__file__).resolve().parent.parent
PAGE = ROOT / "docs" / "modelling.md"


def _blocks():
    blocks = re.findall(r"```python\n(.*?)```", PAGE.read_text(), re.S)
    assert blocks, "docs/modelling.md has no Python example"
    return blocks


def test_page_runs_without_physics():
    ns = {}
    for code in _blocks():
        if "physics=True" in code:
            continue
        exec(compile(code, str(PAGE), "exec"), ns)


@pytest.mark.physics
def test_page_runs_with_physics(tmp_path, monkeypatch):
    pytest.importorskip("pybullet")
    monkeypatch.setattr("tempfile.mkdtemp", lambda *a, **k: str(tmp_path))
    ns = {}
    for code in _blocks():
        exec(compile(code, str(PAGE), "exec"), ns)
    assert (tmp_path / "render" / "filmstrip.png").exists()
    assert (tmp_path / "physics.json").exists() and (tmp_path / "domain.pddl").exists()


def cups():
    d = DomainBuilder("cups")
    cup, tray = d.types("cup", "tray")
    preds = dict(on=d.predicate("on", cup, tray), clear=d.predicate("clear", tray),
                 holding=d.predicate("holding", cup), handempty=d.predicate("handempty"))
    return d, cup, tray, preds


def _raised_by(excinfo, line_text):
    """The error's last frame outside ocplan/model.py is the user's line."""
    frames = [f for f in traceback.extract_tb(excinfo.tb) if not f.filename.endswith("ocplan/model.py")]
    assert frames[-1].filename == __file__
    assert line_text in frames[-1].line, frames[-1].line


def test_builds_the_parser_trees():
    d, cup, tray, p = cups()
    with d.action("pick", c=cup, t=tray) as a:
        a.pre(p["on"](a.c, a.t), p["handempty"]())
        a.eff(p["holding"](a.c), ~p["on"](a.c, a.t), p["clear"](a.t), ~p["handempty"]())
    schema = d.build().schema("pick")
    assert schema.params == (ast.Parameter("c", ("cup",)), ast.Parameter("t", ("tray",)))
    assert schema.pre == ast.And((ast.Atom("on", (ast.Variable("c"), ast.Variable("t"))),
                                  ast.Atom("handempty")))
    assert schema.delete == (ast.Atom("on", (ast.Variable("c"), ast.Variable("t"))), ast.Atom("handempty"))
    assert d.check() == d.build()
    prob = d.problem("p", objects={"c1": cup, "t1": tray, "t2": tray},
                     init=[p["on"]("c1", "t1"), p["handempty"]()], goal=[p["holding"]("c1")])
    assert parse_problem(prob.pddl(), "<p>", d.build()) == prob.build()
    r = prob.solve()
    assert [str(s) for s in r.plan] == ["(pick c1 t1)"]
    assert prob.validate(r.plan).valid
    assert not prob.validate([("pick", "c1", "t2")]).valid


def test_adl_round_trip_and_solve():
    d, cup, tray, p = cups()
    on, clear = p["on"], p["clear"]
    with d.action("sweep", s=tray, t=tray) as a:
        a.pre(~eq(a.s, a.t), exists(cup, lambda c: on(c, a.s)) | imply(clear(a.s), clear(a.t)),
              forall(cup, lambda c: ~on(c, a.t)))
        a.eff(forall(cup, lambda c: when(on(c, a.s), on(c, a.t), ~on(c, a.s))), clear(a.s))
        a.cost(3)
    dom = d.build()
    assert dom.uses_costs and dom.schema("sweep").cost == 3
    assert ":conditional-effects" in dom.requirements and ":equality" in dom.requirements
    assert parse_domain(d.pddl()) == dom
    prob = d.problem("p", objects={"a": cup, "b": cup, "x": tray, "y": tray},
                     init=[on("a", "x"), on("b", "x")], goal=[on("a", "y"), on("b", "y")])
    r = prob.solve()
    assert [str(s) for s in r.plan] == ["(sweep x y)"] and r.cost == 3
    assert prob.validate(r.plan).valid


def test_one_call_form_and_constants():
    d = DomainBuilder("hand")
    block = d.type("block")
    place = d.type("place")
    home = d.constant("home", place)
    at = d.predicate("at", block, place)
    d.action("back", {"b": block, "p": place}, pre=lambda a: [at(a.b, a.p), ~eq(a.p, home)],
             eff=lambda a: [at(a.b, home), ~at(a.b, a.p)])
    prob = d.problem("p", objects={"b1": block, "away": place}, init=[at("b1", "away")],
                     goal=at("b1", "home"))
    assert [str(s) for s in prob.solve().plan] == ["(back b1 away)"]
    assert parse_domain(d.pddl()) == d.build()


def test_wrong_arity():
    d, cup, tray, p = cups()
    with pytest.raises(InputError, match=r"predicate 'on' takes 2 argument\(s\) \(cup, tray\), got 1") as e:
        p["on"]("c1")
    _raised_by(e, 'p["on"]("c1")')


def test_undeclared_predicate_is_not_a_predicate():
    d, cup, tray, p = cups()
    with d.action("pick", c=cup, t=tray) as a:
        with pytest.raises(InputError, match="expected a formula") as e:
            a.pre(("on", a.c, a.t))
        _raised_by(e, 'a.pre(("on", a.c, a.t))')
        a.eff(p["holding"](a.c))
    other = DomainBuilder("other")
    lid = other.predicate("lid", other.type("cup"))
    with d.action("cover", c=cup) as a:
        with pytest.raises(InputError, match="predicate 'lid' is not declared in domain 'cups'") as e:
            a.eff(lid(a.c))
        _raised_by(e, "a.eff(lid(a.c))")
        a.eff(p["holding"](a.c))


def test_undeclared_type_and_predicate_of_another_domain():
    d, cup, tray, p = cups()
    foreign = DomainBuilder("other").type("lid")
    with pytest.raises(InputError, match="type 'lid' is not declared in domain 'cups'") as e:
        d.predicate("covered", cup, foreign)
    _raised_by(e, "d.predicate(\"covered\", cup, foreign)")
    with pytest.raises(InputError, match="predicate 'on' is declared twice"):
        d.predicate("on", cup, tray)


def test_wrong_type_of_a_parameter():
    d, cup, tray, p = cups()
    with d.action("pick", c=cup, t=tray) as a:
        with pytest.raises(InputError, match=r"argument 1 of 'on': \?t is a tray, expected a cup") as e:
            p["on"](a.t, a.c)
        _raised_by(e, 'p["on"](a.t, a.c)')
        a.eff(p["holding"](a.c))


def test_variable_not_a_parameter():
    d, cup, tray, p = cups()
    with d.action("pick", c=cup, t=tray) as pick:
        pick.eff(p["holding"](pick.c))
    with d.action("drop", c=cup) as a:
        with pytest.raises(InputError, match=r"action 'drop', precondition: \?t is not a parameter of 'drop'") as e:
            a.pre(p["on"](a.c, pick.t))
        _raised_by(e, "a.pre(p[\"on\"](a.c, pick.t))")
        with pytest.raises(InputError, match="action 'drop' has no parameter 'x'") as e:
            a.x
        _raised_by(e, "a.x")
        a.eff(~p["holding"](a.c))


def test_unknown_object_and_wrong_object_type():
    d, cup, tray, p = cups()
    with d.action("pick", c=cup, t=tray) as a:
        a.eff(p["holding"](a.c))
    with pytest.raises(InputError, match=r"unknown object 'c9' \(objects: c1, t1\)") as e:
        d.problem("p", objects={"c1": cup, "t1": tray}, init=[p["on"]("c9", "t1")])
    _raised_by(e, "d.problem(")
    with pytest.raises(InputError, match="'t1' is a tray, expected a cup") as e:
        d.problem("p", objects={"c1": cup, "t1": tray}, goal=[p["holding"]("t1")])
    _raised_by(e, "d.problem(")
    prob = d.problem("p", objects={"c1": cup, "t1": tray})
    with pytest.raises(InputError, match="is not a positive atom") as e:
        prob.init(~p["clear"]("t1"))
    _raised_by(e, 'prob.init(~p["clear"]("t1"))')


def test_object_name_in_an_action_must_be_a_constant():
    d, cup, tray, p = cups()
    with d.action("pick", c=cup) as a:
        with pytest.raises(InputError, match="'t1' is not a constant of domain 'cups'") as e:
            a.pre(p["on"](a.c, "t1"))
        _raised_by(e, 'a.pre(p["on"](a.c, "t1"))')
        a.eff(p["holding"](a.c))


def test_effect_must_be_a_literal_and_python_and_is_refused():
    d, cup, tray, p = cups()
    with d.action("pick", c=cup, t=tray) as a:
        with pytest.raises(InputError, match="an effect must be a literal") as e:
            a.eff(p["holding"](a.c) | p["clear"](a.t))
        _raised_by(e, "a.eff(")
        with pytest.raises(InputError, match="use & | ~"):
            a.pre(p["clear"](a.t) and p["handempty"]())
        a.eff(p["holding"](a.c))


def test_action_without_effect_and_bad_names():
    d, cup, tray, p = cups()
    with pytest.raises(InputError, match="action 'noop' has no effect"):
        with d.action("noop", c=cup):
            pass
    with pytest.raises(InputError, match="a type name must be a PDDL name"):
        d.type("two words")


def test_physics_mapping_checked_when_declared():
    d, cup, tray, p = cups()
    with pytest.raises(InputError):
        d.physics({"format": "ocplan-physics", "version": 1})
    prob = d.problem("p", objects={"c1": cup})
    with pytest.raises(InputError, match="has no physics mapping"):
        prob.validate([], physics=True)


def test_write(tmp_path):
    d, cup, tray, p = cups()
    with d.action("pick", c=cup, t=tray) as a:
        a.pre(p["on"](a.c, a.t))
        a.eff(p["holding"](a.c), ~p["on"](a.c, a.t))
    prob = d.problem("two", objects={"c1": cup, "t1": tray}, init=[p["on"]("c1", "t1")],
                     goal=[p["holding"]("c1")])
    dpath, ppath = d.write(tmp_path), prob.write(tmp_path)
    from ocplan.api import solve

    assert [str(s) for s in solve(ppath, dpath).plan] == ["(pick c1 t1)"]
