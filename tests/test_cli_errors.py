"""Bad input gets one clear line and a documented exit code, never a traceback."""
import subprocess
import sys

import pytest

from ocplan import exitcodes


def run(*args, cwd=None):
    proc = subprocess.run([sys.executable, "-m", "ocplan", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=60)
    assert "Traceback" not in proc.stderr, proc.stderr
    return proc


def test_missing_problem_file(tmp_path):
    proc = run("solve", str(tmp_path / "nope.pddl"), "--domain", str(tmp_path / "d.pddl"))
    assert proc.returncode == exitcodes.INPUT_ERROR
    assert "PDDL file not found" in proc.stderr and proc.stderr.count("\n") == 1


def test_missing_problem_file_without_domain_says_so(tmp_path):
    proc = run("solve", str(tmp_path / "nope.pddl"))
    assert proc.returncode == exitcodes.INPUT_ERROR
    assert proc.stderr == f"{tmp_path / 'nope.pddl'}: error: problem file not found\n"


def test_no_domain_found(tmp_path):
    p = tmp_path / "p01.pddl"
    p.write_text("(define (problem p) (:domain nowhere-to-be-found) (:init) (:goal (and)))")
    proc = run("solve", str(p))
    assert proc.returncode == exitcodes.INPUT_ERROR
    assert "no domain file found" in proc.stderr and "--domain" in proc.stderr


def test_syntax_error_has_position(tmp_path):
    d = tmp_path / "domain.pddl"
    d.write_text("(define (domain d)\n  (:predicates (p))\n  (:action a :parameters () "
                 ":precondition (p) :effect (not (p)))")
    p = tmp_path / "p.pddl"
    p.write_text("(define (problem p) (:domain d) (:init (p)) (:goal (not (p))))")
    proc = run("solve", str(p))
    assert proc.returncode == exitcodes.INPUT_ERROR
    assert proc.stderr.startswith(f"{d}:1:1: error: unbalanced parentheses")


def test_unsupported_construct_exit_code(tmp_path):
    # Requirements are declarations: :fluents alone is fine, a changing fluent is not.
    d = tmp_path / "domain.pddl"
    d.write_text("(define (domain d) (:requirements :strips :fluents) (:predicates (p))\n"
                 " (:functions (fuel)) (:action a :effect (and (p) (decrease (fuel) 1))))")
    p = tmp_path / "p.pddl"
    p.write_text("(define (problem p) (:domain d) (:init) (:goal (p)))")
    proc = run("solve", str(p))
    assert proc.returncode == exitcodes.UNSUPPORTED
    assert f"{d}:2:50: error: in action 'a', :effect: (decrease ...) changes a numeric fluent" \
        in proc.stderr


@pytest.mark.parametrize("args", [
    ["solve"], ["solve", "x.pddl", "--time-limit", "-3"], ["solve", "x.pddl", "--frobnicate"],
    ["nonsense-command"],
])
def test_usage_errors(args):
    proc = run(*args)
    assert proc.returncode == exitcodes.INPUT_ERROR
    assert "Error" in proc.stderr or "error" in proc.stderr


def test_plan_file_never_overwrites_a_non_plan(tmp_path):
    d = tmp_path / "domain.pddl"
    d.write_text("(define (domain d) (:predicates (p)) (:action a :parameters () "
                 ":precondition (and) :effect (p)))")
    p = tmp_path / "p.pddl"
    p.write_text("(define (problem p) (:domain d) (:init) (:goal (p)))")
    before = d.read_text()
    proc = run("solve", str(p), "--plan-file", str(d))
    assert proc.returncode == exitcodes.INPUT_ERROR and "not overwritten" in proc.stderr
    assert d.read_text() == before
    plan = tmp_path / "p.plan"
    assert run("solve", str(p), "--plan-file", str(plan)).returncode == 0
    assert run("solve", str(p), "--plan-file", str(plan)).returncode == 0  # a plan may be replaced
    assert "(a)" in plan.read_text()
