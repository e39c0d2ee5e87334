"""The metamorphic set: a task written another way (renamed, shuffled, untyped,
one type, constants; bench/variants.py) has the same optimal cost, the same
ground task size, and --optimal does not multiply it."""
import importlib.util
from pathlib import Path

import pytest

from ocplan import generate
from ocplan.api import instantiate, solve
from ocplan.pddl import parse_domain, parse_problem

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("variants", ROOT / "bench" / "variants.py")
variants = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(variants)

IPC = ROOT / "tests" / "data" / "ipc"
TASKS = ["gripper/p01.pddl", "logistics00/p01.pddl", "depot/p01.pddl", "blocks/p02.pddl", "stacking-oc",
         "stacking-hybrid"]


def _texts(name, tmp_path_factory):
    if name.startswith("stacking-"):
        enc = name.split("-")[1]
        out = tmp_path_factory.mktemp(name)
        inst = generate.generate_stacking(2, 4, enc, out)
        problem = inst.problem_files[enc]
        return (problem.parent / "domain.pddl").read_text(), problem.read_text()
    problem = IPC / name
    return (problem.parent / "domain.pddl").read_text(), problem.read_text()


def _task(domain_text, problem_text):
    dom = parse_domain(domain_text, "<domain>")
    return dom, parse_problem(problem_text, "<problem>", dom)


@pytest.fixture(scope="module")
def shipped(tmp_path_factory):
    out = {}
    for name in TASKS:
        d, p = _texts(name, tmp_path_factory)
        dom, prob = _task(d, p)
        result = solve(prob, dom, optimal=True)
        assert result.optimal
        out[name] = (d, p, result.cost, len(instantiate(dom, prob).operators))
    return out


def _applies(name, variant):
    """Merging types keeps the task only where the preconditions tell the kinds
    apart anyway (one type: the oc domain; tables as blocks: both stacking
    domains); elsewhere it changes the task or does nothing."""
    if variant == "one_type":
        return name == "stacking-oc"
    if variant == "tables_are_blocks":
        return name.startswith("stacking-")
    return True


@pytest.mark.parametrize("name,variant", [(n, v) for n in TASKS for v in sorted(variants.VARIANTS)
                                          if _applies(n, v)])
def test_a_rewritten_task_has_the_same_optimum_and_size(shipped, name, variant):
    d, p, cost, operators = shipped[name]
    vd, vp = variants.variant_texts(d, p, variant, seed=3)
    dom, prob = _task(vd, vp)
    written = len(instantiate(dom, prob).operators)
    if (name, variant) != ("stacking-hybrid", "tables_are_blocks"):
        assert written == operators
    # (the hybrid domain's pick relies on the types: with tables typed as blocks
    # more operators are reachable; they never shorten a plan)
    result = solve(prob, dom, optimal=True)
    assert result.optimal and result.cost == cost
    # symmetry may use a subgroup, but never a much bigger task than the one written
    assert result.statistics["operators"] <= 1.25 * written


def _tokens(text):
    return text.replace("(", " ( ").replace(")", " ) ").split()


def test_the_rewritings_really_rewrite(shipped):
    d, p, _, _ = shipped["logistics00/p01.pddl"]
    original = [variants.write(variants.read(t)) for t in (d, p)]
    renamed = variants.variant_texts(d, p, "renamed", seed=1)
    assert "truck" not in _tokens(renamed[0]) and "at" not in _tokens(renamed[1])
    assert len(_tokens(renamed[0])) == len(_tokens(original[0]))
    typed_d, typed_p, _, _ = shipped["stacking-oc"]
    untyped = variants.variant_texts(typed_d, typed_p, "untyped")
    assert ":types" not in untyped[0] and "(is-block ?" in untyped[0] and "(is-block a)" in untyped[1]
    assert "(is-location a)" in untyped[1]  # and its supertypes
    shuffled = variants.variant_texts(d, p, "shuffled", seed=2)
    for new, old in zip(shuffled, original):
        assert new.strip() != old.strip() and sorted(_tokens(new)) == sorted(_tokens(old))
    constants = variants.variant_texts(d, p, "constants")
    assert ":objects" not in constants[1] and ":constants" in constants[0]
