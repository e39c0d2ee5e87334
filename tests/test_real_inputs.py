"""Real inputs written outside the project: PDDL as the FOON-to-PDDL generator writes it.

The FOON-to-PDDL generator (https://github.com/davidpaulius/foon_to_pddl) writes
cooking/manipulation domains with object-centred predicates (in, on, under), zero-parameter
actions over domain constants, a type declared as its own supertype (``object - object``),
effects that restate preconditions, and ``(:requirements :adl)``.  Its own example
(GPL-3.0, not kept in this repository: tests/data/foon/README.md) is checked by
``bench/foon_example.py``; the test here uses a domain written for this project with the
same constructs, so it always runs.
"""
import subprocess
import sys
from pathlib import Path

from ocplan.api import solve
from ocplan.pddl.parser import parse_domain_file, parse_problem_file
from ocplan.validate.symbolic import validate_symbolic


def solve_and_validate(problem: Path, domain: Path):
    result = solve(str(problem), str(domain))
    assert result.status.name == "SOLVED", result
    steps = [(s.action, *s.args) for s in result.plan]
    check = validate_symbolic(parse_domain_file(str(domain)), parse_problem_file(str(problem)), steps)
    assert check.valid, check.message
    return result, steps


def run_cli(*args):
    proc = subprocess.run([sys.executable, "-m", "ocplan", *map(str, args)],
                          capture_output=True, text=True, timeout=120)
    assert "Traceback" not in proc.stderr, proc.stderr
    return proc


# --- the same constructs in domains written for this project -----------------------------------

KITCHEN_DOMAIN = """\
(define (domain kitchen_ocp)
  (:requirements :adl)
  (:types object - object)
  (:constants air counter pot lid rice stove - object)
  (:predicates (in ?a - object ?b - object) (on ?a - object ?b - object)
               (under ?a - object ?b - object) (is-cooked ?a - object))
  ; zero-parameter operators over constants; effects restate unchanged preconditions
  (:action move_pot_0
    :parameters ()
    :precondition (and (on counter pot) (under pot counter))
    :effect (and (on stove pot) (under pot stove) (not (on counter pot))
                 (not (under pot counter))))
  (:action add_rice_1
    :parameters ()
    :precondition (and (in pot air) (on stove pot) (under pot stove))
    :effect (and (in pot rice) (under rice pot) (on stove pot) (not (in pot air))))
  (:action cover_2
    :parameters ()
    :precondition (and (in pot rice) (on counter lid))
    :effect (and (on pot lid) (under lid pot) (in pot rice) (not (on counter lid))))
  (:action cook_3
    :parameters ()
    :precondition (and (in pot rice) (on pot lid) (on stove pot))
    :effect (and (is-cooked rice) (in pot rice))))
"""

KITCHEN_PROBLEM = """\
(define (problem kitchen_ocp)
  (:domain kitchen_ocp)
  (:init (on counter pot) (under pot counter) (in pot air) (on counter lid))
  (:goal (and (is-cooked rice) (on pot lid) (on stove pot))))
"""


def test_foon_style_domain(tmp_path):
    domain = tmp_path / "domain.pddl"
    problem = tmp_path / "problem.pddl"
    domain.write_text(KITCHEN_DOMAIN)
    problem.write_text(KITCHEN_PROBLEM)
    result, steps = solve_and_validate(problem, domain)
    assert [s[0] for s in steps] == ["move_pot_0", "add_rice_1", "cover_2", "cook_3"]
    assert result.cost == 4
    proc = run_cli("solve", problem, "--domain", domain, "--quiet", "--validate")
    assert proc.returncode == 0, proc.stderr
