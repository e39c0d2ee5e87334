"""The IPC plan reader and writer (ocplan/pddl/plans.py)."""
import pytest
from hypothesis import given, settings, strategies as st

from ocplan.errors import InputError, OcplanError, PlanFormatError
from ocplan.pddl.plans import format_plan, parse_plan, read_plan_file, write_plan_file


def test_reads_fast_downward_output():
    plan = parse_plan("(pick-up b)\n(stack b a)\n; cost = 2 (unit cost)\n")
    assert [(s.action, s.args) for s in plan.steps] == [("pick-up", ("b",)), ("stack", ("b", "a"))]
    assert [s.line for s in plan.steps] == [1, 2]
    assert plan.cost == 2


def test_case_comments_numbers_durations():
    text = ("; a comment line\n"
            "(PICK-UP B) ; trailing comment\n"
            "   0: (Stack B  A) [1]\n"
            "\n"
            "1.5: (put-down_x c)\n"
            "time 0.01\n")
    plan = parse_plan(text)
    assert [(s.action, s.args) for s in plan.steps] == [
        ("pick-up", ("b",)), ("stack", ("b", "a")), ("put-down_x", ("c",))]
    assert [(s.line, s.col) for s in plan.steps] == [(2, 1), (3, 7), (5, 6)]
    assert plan.steps[0].text == "(PICK-UP B)"
    assert plan.cost is None


def test_step_may_span_lines():
    plan = parse_plan("(stack\n  b ; the top\n  a)\n")
    assert plan.steps[0].args == ("b", "a") and plan.steps[0].text == "(stack b a)"


def test_header_paths_relative_to_plan_folder(tmp_path):
    f = tmp_path / "sub" / "p01.plan"
    f.parent.mkdir()
    f.write_text("; domain: ../domain.pddl\n; problem: /abs/p01.pddl\n(a)\n")
    plan = read_plan_file(f)
    assert plan.domain_file == str(tmp_path / "sub" / ".." / "domain.pddl")
    assert plan.problem_file == "/abs/p01.pddl"


@pytest.mark.parametrize("text, where, what", [
    ("(a b", "1:1", "unclosed"),
    ("(a 1)", "1:4", "number"),
    ("a b)", "1:1", "expected '('"),
    ("(a b)\n(c d) x", "2:7", "unexpected 'x'"),
    ("(a b) [x]", "1:7", "duration"),
    ("(a %)", "1:4", "unexpected character"),
    ("()", "1:2", "action name"),
    ("(a (b))", "1:4", "unexpected '('"),
])
def test_syntax_errors_have_file_line_col(text, where, what):
    with pytest.raises(PlanFormatError) as e:
        parse_plan(text, "x.plan")
    assert str(e.value).startswith(f"x.plan:{where}: error:")
    assert what in str(e.value)


def test_missing_and_unreadable_files(tmp_path):
    with pytest.raises(InputError, match="not found"):
        read_plan_file(tmp_path / "nope.plan")
    with pytest.raises(InputError, match="directory"):
        read_plan_file(tmp_path)
    (tmp_path / "bin.plan").write_bytes(b"\xff\xfe\x00(")
    with pytest.raises(OcplanError):
        read_plan_file(tmp_path / "bin.plan")


def test_format_plan_is_lower_case_ipc():
    steps = [("PICK", "A", "B"), ("place", "a", "c")]
    assert format_plan(steps, 2, True) == "(pick a b)\n(place a c)\n; cost = 2 (unit cost)\n"
    text = format_plan(steps, 7, False, "d.pddl", "p.pddl")
    assert text.splitlines() == ["; domain: d.pddl", "; problem: p.pddl", "(pick a b)", "(place a c)",
                                 "; cost = 7 (general cost)"]


def test_write_and_read_back(tmp_path):
    (tmp_path / "domain.pddl").write_text("x")
    (tmp_path / "probs").mkdir()
    (tmp_path / "probs" / "p01.pddl").write_text("x")
    out = tmp_path / "plans" / "p01.plan"
    out.parent.mkdir()
    write_plan_file(out, [("a", "x")], 1, True, tmp_path / "domain.pddl", tmp_path / "probs" / "p01.pddl")
    assert out.read_text().startswith("; domain: ../domain.pddl\n; problem: ../probs/p01.pddl\n")
    plan = read_plan_file(out)
    assert [(s.action, s.args) for s in plan.steps] == [("a", ("x",))]
    from pathlib import Path
    assert Path(plan.domain_file).resolve() == (tmp_path / "domain.pddl").resolve()
    assert Path(plan.problem_file).resolve() == (tmp_path / "probs" / "p01.pddl").resolve()
    with pytest.raises(InputError, match="exists"):
        write_plan_file(out, [("b",)], 1, True)
    assert read_plan_file(out).steps[0].action == "a"   # not overwritten
    write_plan_file(out, [("b",)], 1, True, overwrite=True)
    assert read_plan_file(out).steps[0].action == "b"


names = st.from_regex(r"[A-Za-z_][A-Za-z0-9_\-]{0,8}", fullmatch=True)


@settings(max_examples=150, deadline=None)
@given(st.lists(st.lists(names, min_size=1, max_size=5), max_size=8), st.integers(0, 99), st.booleans())
def test_round_trip(steps, cost, unit):
    text = format_plan([tuple(s) for s in steps], cost, unit, "d.pddl", "p.pddl")
    plan = parse_plan(text)
    assert [(s.action, *s.args) for s in plan.steps] == [tuple(x.lower() for x in s) for s in steps]
    assert plan.cost == cost


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet="()[]:;01 \n\tabAB-_%.", max_size=60))
def test_garbage_never_crashes(text):
    try:
        parse_plan(text, "g.plan")
    except PlanFormatError as e:
        assert str(e).startswith("g.plan:")
