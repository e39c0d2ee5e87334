"""The console entry point: a plain ``ocplan solve`` is read without click, and
that reader agrees with the click command on every command line it accepts."""
import subprocess
import sys

import click
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ocplan import exitcodes
from ocplan.cli import solve as click_solve
from ocplan.entry import read_solve_args


def click_params(args):
    """The parameters click passes to the solve command, or None if it refuses ARGS."""
    try:
        ctx = click_solve.make_context("solve", list(args), resilient_parsing=False)
    except (click.exceptions.UsageError, click.exceptions.Exit):
        return None
    return ctx.params


ACCEPTED = [
    ["p.pddl"],
    ["p.pddl", "--domain", "d.pddl"],
    ["-d", "d.pddl", "p.pddl"],
    ["p.pddl", "--domain=d.pddl", "--search=gbfs", "--heuristic=hff"],
    ["p.pddl", "-s", "astar", "-H", "lmcut", "--optimal"],
    ["p.pddl", "--weight", "2.5", "-s", "wastar"],
    ["p.pddl", "-w", "1"],
    ["p.pddl", "--time-limit", "0", "--memory-limit", "1"],
    ["p.pddl", "--time-limit=30", "--memory-limit=2048.5"],
    ["p.pddl", "-o", "out.plan", "--json", "--validate", "--physics", "--raw-plan", "-q"],
    ["--quiet", "p.pddl", "--plan-file", "x.plan"],
]

LEFT_TO_CLICK = [
    [],                                        # no problem
    ["--help"],
    ["p.pddl", "--help"],
    ["a.pddl", "b.pddl"],                      # two problems
    ["p.pddl", "--nonsense"],
    ["p.pddl", "--domain"],                    # value missing
    ["p.pddl", "--domain", "--json"],
    ["p.pddl", "--weight", "x"],
    ["p.pddl", "--weight", "0.5"],            # usage error: weight < 1
    ["p.pddl", "--optimal", "--weight", "3"],  # usage error
    ["p.pddl", "--physics"],                   # usage error: needs --validate
    ["p.pddl", "--time-limit", "-1"],
    ["p.pddl", "--memory-limit", "0.5"],
    ["p.pddl", "--time-limit", "nan"],
    ["p.pddl", "--json=yes"],
    ["p.pddl", "-qd", "d.pddl"],               # clustered short options: click's job
    ["p.pddl", "-dd.pddl"],
    ["p.pddl", "-s", "gbfs", "-s", "astar"],   # repeated
    ["p.pddl", "--", "x"],
    ["-", "--domain", "d.pddl"],
]


@pytest.mark.parametrize("args", ACCEPTED, ids=" ".join)
def test_plain_solve_lines_read_as_click_reads_them(args):
    ours = read_solve_args(args)
    assert ours is not None
    assert ours == click_params(args)


@pytest.mark.parametrize("args", LEFT_TO_CLICK, ids=lambda a: " ".join(a) or "(empty)")
def test_anything_unusual_goes_to_click(args):
    assert read_solve_args(args) is None


def test_a_directory_is_left_to_click(tmp_path):
    assert read_solve_args([str(tmp_path)]) is None
    assert read_solve_args(["p.pddl", "--domain", str(tmp_path)]) is None
    assert click_params([str(tmp_path)]) is None


TOKENS = ["p.pddl", "d.pddl", "-d", "--domain", "--domain=d.pddl", "-s", "gbfs", "--search",
          "-H", "hff", "--heuristic=lmcut", "--optimal", "-w", "--weight", "2", "0.5", "1e3",
          "--weight=1.5", "--time-limit", "--time-limit=3", "-1", "--memory-limit", "100",
          "-o", "x.plan", "--plan-file=y.plan", "--json", "--validate", "--physics",
          "--raw-plan", "-q", "--quiet", "-qd", "--", "-", "--bogus", "inf", "=", "--json=1"]


@settings(max_examples=400, deadline=None)
@given(st.lists(st.sampled_from(TOKENS), max_size=7))
def test_reader_never_disagrees_with_click(args):
    ours = read_solve_args(args)
    if ours is not None:
        assert ours == click_params(args), args


def _run(code, *args, tmp_path):
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True,
                          timeout=60, cwd=tmp_path)


def test_plain_solve_does_not_import_click_or_typing(tmp_path):
    """Start-up guard: click (25 ms) and typing (4.5 ms) are not needed to solve.
    (An editable install's import finder may load typing before ocplan runs.)"""
    (tmp_path / "domain.pddl").write_text(
        "(define (domain d) (:predicates (p)) (:action a :effect (p)))")
    (tmp_path / "p.pddl").write_text("(define (problem q) (:domain d) (:goal (p)))")
    code = ("import sys\ntyping_before = 'typing' in sys.modules\n"
            "from ocplan.entry import main\n"
            "try:\n    main(sys.argv[1:])\nexcept SystemExit as e:\n    code = e.code\n"
            "print(code, 'click' in sys.modules, typing_before or 'typing' not in sys.modules)")
    out = _run(code, "solve", "p.pddl", "--quiet", tmp_path=tmp_path)
    assert out.stdout.splitlines() == ["(a)", "; cost = 1 (unit cost)", "0 False True"], out.stderr
    # A mistake goes to click, for its message.
    out = _run(code, "solve", "p.pddl", "--weight", "0.5", tmp_path=tmp_path)
    assert out.stdout.splitlines()[-1].split()[:2] == [str(exitcodes.INPUT_ERROR), "True"]
    assert "--weight must be at least 1" in out.stderr


def test_both_paths_report_input_errors_alike(tmp_path):
    """The same one-line error and exit code with and without click."""
    bad = tmp_path / "p.pddl"
    bad.write_text("(define (problem q) (:domain d) (:goal (p))")
    (tmp_path / "domain.pddl").write_text("(define (domain d) (:predicates (p)))")
    quick = subprocess.run([sys.executable, "-m", "ocplan", "solve", str(bad)],
                           capture_output=True, text=True, timeout=60)
    via_click = subprocess.run([sys.executable, "-m", "ocplan", "solve", str(bad), "-q", "-q"],
                               capture_output=True, text=True, timeout=60)
    assert quick.returncode == via_click.returncode == exitcodes.INPUT_ERROR
    assert quick.stderr == via_click.stderr
    assert quick.stderr.count("\n") == 1 and "error:" in quick.stderr
