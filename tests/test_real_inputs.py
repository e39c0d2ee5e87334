"""Real inputs written outside the project: PDDL from the FOON-to-PDDL generator.

The FOON-to-PDDL generator (https://github.com/davidpaulius/foon_to_pddl) writes
cooking/manipulation domains with object-centred predicates (in, on, under), zero-parameter
actions over domain constants, a type declared as its own supertype (``object - object``),
effects that restate preconditions, and ``(:requirements :adl)``.  Its example
``foon_examples/FOON-pour_water_{domain,problem}.pddl`` is solved by Fast Downward in 2 steps.

The upstream files are not kept in this repository (tests/data/foon/README.md says why and how
to supply them); the test of them runs when they are found, in this order:

1. ``tests/data/foon/FOON-pour_water_{domain,problem}.pddl``;
2. the folder named by ``OCPLAN_FOON_DIR``;
3. the git directory (bare or not) of a clone named by ``OCPLAN_FOON_GIT``, read at the pinned
   commit with ``git show``.

Whatever the source, the bytes are checked against the SHA-256 of the pinned upstream files.
The FOON-style tests below them use small domains written for this project (no upstream text)
with the same constructs, so they always run.
"""
import hashlib
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from ocplan.api import solve
from ocplan.pddl.parser import parse_domain_file, parse_problem_file
from ocplan.validate.symbolic import validate_symbolic

FOON_DATA = Path(__file__).resolve().parent / "data" / "foon"
FOON_COMMIT = "f36a099f800607825466255513ad7057c7c7a877"
FOON_FILES = {
    "FOON-pour_water_domain.pddl":
        "5b44627ab33861c260551de3898191a72cce624c5f6256fb2e6d54bae8da5371",
    "FOON-pour_water_problem.pddl":
        "43c5e0edba3ebb58a881c337ccb25fc9695238927e59e570857e4765be4ae97d",
}


def _from_folder(folder: Path):
    if not all((folder / name).is_file() for name in FOON_FILES):
        return None
    return folder


def _from_git(git_dir: str, dest: Path):
    if shutil.which("git") is None:
        return None
    for name in FOON_FILES:
        proc = subprocess.run(["git", "--git-dir", git_dir, "show",
                               f"{FOON_COMMIT}:foon_examples/{name}"],
                              capture_output=True, timeout=60)
        if proc.returncode != 0:
            return None
        (dest / name).write_bytes(proc.stdout)
    return dest


@pytest.fixture(scope="module")
def foon_dir(tmp_path_factory) -> Path:
    """The folder holding the pinned upstream FOON example (see the module docstring)."""
    dest = tmp_path_factory.mktemp("foon")
    found = _from_folder(FOON_DATA)
    if found is None and os.environ.get("OCPLAN_FOON_DIR"):
        found = _from_folder(Path(os.environ["OCPLAN_FOON_DIR"]))
    if found is None and os.environ.get("OCPLAN_FOON_GIT"):
        git_dir = Path(os.environ["OCPLAN_FOON_GIT"])
        if (git_dir / ".git").exists():
            git_dir = git_dir / ".git"
        found = _from_git(str(git_dir), dest)
    if found is None:
        pytest.skip("upstream FOON example not available: put FOON-pour_water_{domain,problem}.pddl "
                    "in tests/data/foon/ or OCPLAN_FOON_DIR, or set OCPLAN_FOON_GIT to a clone of "
                    "github.com/davidpaulius/foon_to_pddl (tests/data/foon/README.md)")
    for name, digest in FOON_FILES.items():
        got = hashlib.sha256((found / name).read_bytes()).hexdigest()
        assert got == digest, f"{found / name} is not the pinned upstream file ({FOON_COMMIT})"
    return found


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


# --- the upstream example ---------------------------------------------------------------------

def test_foon_pour_water_api(foon_dir):
    domain = foon_dir / "FOON-pour_water_domain.pddl"
    problem = foon_dir / "FOON-pour_water_problem.pddl"
    result, steps = solve_and_validate(problem, domain)
    # Fast Downward's plan; the only plan of 2 steps (pouring needs the cup filled first).
    assert steps == [("fill_0",), ("pour_water_1",)]
    assert result.cost == 2


def test_foon_pour_water_cli(foon_dir, tmp_path):
    domain = foon_dir / "FOON-pour_water_domain.pddl"
    problem = foon_dir / "FOON-pour_water_problem.pddl"
    plan = tmp_path / "plan.txt"
    proc = run_cli("solve", problem, "--domain", domain, "--plan-file", plan, "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert [line for line in proc.stdout.splitlines() if not line.startswith(";")] == \
        ["(fill_0)", "(pour_water_1)"]
    proc = run_cli("validate", plan, "--domain", domain, "--problem", problem)
    assert proc.returncode == 0, proc.stdout + proc.stderr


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
