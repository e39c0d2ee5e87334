"""``ocplan validate``: file lookup, output, exit codes, no tracebacks."""
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from ocplan import exitcodes
from ocplan.validate.command import validate_command

ROOT = Path(__file__).resolve().parents[2]
OC = ROOT / "domains" / "oc"


def run(*args):
    result = CliRunner().invoke(validate_command, [str(a) for a in args])
    assert result.exception is None or isinstance(result.exception, SystemExit), result.exception
    return result


def copy_paper(tmp_path, header=True, plan_name="paper-16.plan"):
    shutil.copy(OC / "domain.pddl", tmp_path / "domain.pddl")
    shutil.copy(OC / "paper-16.pddl", tmp_path / "paper-16.pddl")
    text = (OC / "paper-16.plan").read_text()
    if not header:
        text = "\n".join(ln for ln in text.splitlines() if not ln.startswith(("; domain:", "; problem:")))
    (tmp_path / plan_name).write_text(text)
    return tmp_path / plan_name


def test_valid_plan_from_its_header():
    r = run(OC / "paper-16.plan")
    assert r.exit_code == 0 and "Plan valid" in r.output and "Result: VALID" in r.output


def test_lookup_by_stem_and_domain_beside(tmp_path):
    plan = copy_paper(tmp_path, header=False)
    r = run(plan)
    assert r.exit_code == 0, r.output


def test_ipc_domain_name_lookup(tmp_path):
    plan = copy_paper(tmp_path, header=False)
    (tmp_path / "domain.pddl").rename(tmp_path / "domain_paper-16.pddl")
    assert run(plan).exit_code == 0


def test_no_problem_found(tmp_path):
    plan = copy_paper(tmp_path, header=False, plan_name="other.plan")
    r = run(plan)
    assert r.exit_code == exitcodes.INPUT_ERROR and "no problem file found" in r.output
    assert run(plan, "--problem", tmp_path / "paper-16.pddl").exit_code == 0


def test_invalid_plan_exit_1_and_json(tmp_path):
    plan = copy_paper(tmp_path)
    lines = plan.read_text().splitlines()
    first = next(i for i, ln in enumerate(lines) if ln.startswith("(pick"))
    del lines[first]                          # step 1 dropped
    plan.write_text("\n".join(lines) + "\n")
    r = run(plan, "--json")
    assert r.exit_code == exitcodes.PLAN_INVALID
    out = json.loads(r.output)
    assert out["valid"] is False and out["physics"] is None
    sym = out["symbolic"]
    assert sym["valid"] is False and sym["failed_step"] == 1
    assert sym["action"] == "(place left d tablem right on left)"
    assert sym["reason"] == "unsatisfied-precondition"
    assert "(oc left d hand)" in sym["unsatisfied"]


@pytest.mark.physics
def test_physics_json(tmp_path):
    r = run(OC / "paper-16.plan", "--physics", "--json")
    assert r.exit_code == 0
    out = json.loads(r.output)
    assert out["valid"] is True and out["symbolic"]["valid"] is True
    ph = out["physics"]
    assert ph["valid"] is True and ph["failed_step"] is None and ph["check"] is None
    assert set(ph) >= {"valid", "failed_step", "action", "check", "reason", "max_displacement_m"}
    assert 0 < ph["max_displacement_m"] < 1e-3 and len(ph["steps"]) == 16


@pytest.mark.parametrize("plan_text, what", [
    ("(fly d c)\n", "unknown action 'fly'"),
    ("(pick left z c right right left)\n", "unknown object 'z'"),
    ("(pick left d c)\n", "takes 6 arguments"),
])
def test_plan_not_matching_domain_is_input_error(tmp_path, plan_text, what):
    copy_paper(tmp_path)
    (tmp_path / "paper-16.plan").write_text(plan_text)
    r = run(tmp_path / "paper-16.plan")
    assert r.exit_code == exitcodes.INPUT_ERROR and what in r.output


def test_missing_and_malformed_inputs(tmp_path):
    r = run(tmp_path / "nope.plan")
    assert r.exit_code == exitcodes.INPUT_ERROR and "plan file not found" in r.output
    plan = copy_paper(tmp_path)
    r = run(plan, "--domain", tmp_path / "missing.pddl")
    assert r.exit_code == exitcodes.INPUT_ERROR and "domain file not found" in r.output
    (tmp_path / "bad.plan").write_text("; domain: domain.pddl\n; problem: paper-16.pddl\n(pick left d\n")
    r = run(tmp_path / "bad.plan")
    assert r.exit_code == exitcodes.INPUT_ERROR and "bad.plan:3:1: error: unclosed" in r.output
    (tmp_path / "domain.pddl").write_text("(define (domain oc)")
    r = run(plan)
    assert r.exit_code == exitcodes.INPUT_ERROR and "domain.pddl:1:1: error" in r.output


def test_render_refuses_a_folder_with_other_files(tmp_path):
    (tmp_path / "r").mkdir()
    (tmp_path / "r" / "notes.txt").write_text("mine")
    r = run(OC / "paper-16.plan", "--render", tmp_path / "r")
    assert r.exit_code == exitcodes.INPUT_ERROR and "other files" in r.output
    assert (tmp_path / "r" / "notes.txt").read_text() == "mine"


@pytest.mark.physics  # --physics imports pybullet before it looks for the mapping
def test_physics_without_mapping_is_input_error(tmp_path, ipc_dir):
    ipc = ipc_dir / "blocks"
    shutil.copy(ipc / "domain.pddl", tmp_path / "domain.pddl")
    shutil.copy(ipc / "p01.pddl", tmp_path / "p01.pddl")
    (tmp_path / "p01.plan").write_text("(pick-up b)\n(stack b a)\n(pick-up c)\n(stack c b)\n"
                                       "(pick-up d)\n(stack d c)\n; cost = 6 (unit cost)\n")
    assert run(tmp_path / "p01.plan").exit_code == 0
    r = run(tmp_path / "p01.plan", "--physics")
    assert r.exit_code == exitcodes.INPUT_ERROR and "no physics mapping" in r.output


def test_real_process_has_no_traceback(tmp_path):
    proc = subprocess.run([sys.executable, "-c", "from ocplan.validate.command import validate_command as c; c()",
                           str(tmp_path / "none.plan"), "--json"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == exitcodes.INPUT_ERROR and "Traceback" not in proc.stderr
    assert json.loads(proc.stdout)["error"].endswith("plan file not found")
    assert proc.stderr.count("\n") == 1


@pytest.mark.physics
def test_thresholds_are_configurable():
    # 0.05 mm is below the settling of a resting three-block stack: the same plan fails
    r = run(OC / "paper-16.plan", "--physics-param", "max_displacement_m=0.00005", "--json")
    assert r.exit_code == exitcodes.PLAN_INVALID
    assert json.loads(r.output)["physics"]["reason"] == "force"
    r = run(OC / "paper-16.plan", "--physics-param", "max_speed=1")
    assert r.exit_code == exitcodes.INPUT_ERROR and "expected NAME=VALUE" in r.output


def test_symbolic_path_imports_no_physics_libraries():
    code = ("import sys\n"
            "from ocplan.validate.command import run_validate\n"
            f"r = run_validate({str(OC / 'paper-16.plan')!r})\n"
            "assert r.valid\n"
            "print(sorted(m for m in ('numpy', 'pybullet', 'scipy', 'matplotlib') if m in sys.modules))\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[]"
