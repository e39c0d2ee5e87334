"""Instantiation of the 98 IPC problems in tests/data/ipc.

ipc_counts.csv pins ocplan's fact and operator counts (final; relaxed-reachable
before the ground-level pruning of operators without effects or with mutex
preconditions; after relevance pruning) next to Fast Downward's translator counts, measured
with ``fast-downward.py --translate`` ("N of M operators necessary": M
reachable, N after its relevance analysis).
"""
import csv
from pathlib import Path

import pytest

from ocplan.pddl import parse_domain_file, parse_problem_file
from ocplan.task.instantiate import instantiate

from task_check import optimal_plan, plan_is_valid

HERE = Path(__file__).resolve().parent
COUNTS = {row["problem"]: row for row in csv.DictReader(open(HERE / "ipc_counts.csv"))}

_domains: dict = {}


def load(ipc_dir: Path, name: str):
    dom_name, prob = name.split("/")
    if dom_name not in _domains:
        _domains[dom_name] = parse_domain_file(ipc_dir / dom_name / "domain.pddl")
    dom = _domains[dom_name]
    return dom, parse_problem_file(ipc_dir / dom_name / f"{prob}.pddl", dom)


def test_the_table_covers_every_problem(ipc_dir):
    on_disk = sorted(f"{p.parent.name}/{p.stem}" for p in ipc_dir.glob("*/p*.pddl"))
    assert len(on_disk) == 98
    assert on_disk == sorted(COUNTS)


@pytest.mark.parametrize("name", sorted(COUNTS))
def test_ipc_problem_instantiates_with_pinned_counts(ipc_dir, name):
    row = COUNTS[name]
    dom, prob = load(ipc_dir, name)
    task = instantiate(dom, prob)
    assert (task.n_facts, len(task.operators), task.stats.reachable_operators) == (
        int(row["facts"]), int(row["operators"]), int(row["reachable_operators"]))
    keys = [(o.name, o.args) for o in task.operators]
    assert len(set(keys)) == len(keys)
    assert keys == sorted(keys, key=lambda k: ([s.name for s in dom.schemas].index(k[0]), k[1]))
    pruned = instantiate(dom, prob, prune_irrelevant=True)
    assert (pruned.n_facts, len(pruned.operators)) == (int(row["relevant_facts"]),
                                                       int(row["relevant_operators"]))


def test_counts_agree_with_fast_downward():
    """The pinned table against Fast Downward's translator: the same operator
    count on every problem, and a relevance analysis at least as strong (FD's
    works per finite-domain variable, ocplan's per fact)."""
    for name, row in COUNTS.items():
        assert row["operators"] == row["fd_operators"], name
        assert int(row["relevant_operators"]) <= int(row["fd_necessary_operators"]), name


@pytest.mark.parametrize("name, without, with_", [
    ("blocks/p01", 40, 32),  # e.g. (stack a a): (holding a) and (clear a) are mutex
    ("depot/p01", 84, 72),
])
def test_mutex_pruning(ipc_dir, name, without, with_):
    dom, prob = load(ipc_dir, name)
    assert len(instantiate(dom, prob, prune_mutex=False).operators) == without
    assert len(instantiate(dom, prob).operators) == with_


def test_operators_without_effects_are_dropped(ipc_dir):
    # (drive-truck t l l c) deletes and re-adds (at t l): it changes nothing
    dom, prob = load(ipc_dir, "logistics00/p01")
    task = instantiate(dom, prob, prune_mutex=False)
    assert (task.stats.reachable_operators, len(task.operators)) == (84, 78)
    assert task.stats.no_effect_operators == 6
    assert all(o.add or o.delete for o in task.operators)


# Small problems whose state space an exhaustive uniform-cost search covers
# quickly, with their known optimal plan lengths.
SMALL = {"blocks/p01": 6, "blocks/p02": 12, "depot/p01": 10, "driverlog/p01": 7, "gripper/p01": 11,
         "gripper/p02": 17, "miconic/p01": 4, "miconic/p02": 14, "pipesworld-notankage/p01": 5,
         "rovers/p01": 10, "satellite/p01": 9, "storage/p01": 3, "storage/p02": 8, "tpp/p01": 8,
         "tpp/p02": 14, "visitall-opt11-strips/p01": 8, "zenotravel/p01": 6}


@pytest.mark.parametrize("name", sorted(SMALL))
def test_pruning_keeps_the_optimal_cost_and_plans_are_valid(ipc_dir, name):
    dom, prob = load(ipc_dir, name)
    full = instantiate(dom, prob)
    pruned = instantiate(dom, prob, prune_irrelevant=True)
    for task in (full, pruned):
        cost, plan = optimal_plan(task, max_states=50_000)
        assert cost == SMALL[name]
        steps = [(task.operators[i].name, task.operators[i].args) for i in plan]
        assert plan_is_valid(dom, prob, steps)


PYPERPLAN_DOMAINS = ["blocks", "depot", "driverlog", "gripper", "logistics00", "miconic", "rovers",
                     "satellite", "storage", "tpp", "zenotravel"]


@pytest.mark.parametrize("domain", PYPERPLAN_DOMAINS)
def test_operators_are_a_subset_of_pyperplans(ipc_dir, domain):
    """pyperplan grounds without reachability (statics only), so its operators
    must include ocplan's, with the same preconditions and effects."""
    logging = pytest.importorskip("logging")
    logging.getLogger().setLevel(logging.CRITICAL)
    pyperplan_parser = pytest.importorskip("pyperplan.pddl.parser")
    from pyperplan import grounding

    dfile, pfile = ipc_dir / domain / "domain.pddl", ipc_dir / domain / "p02.pddl"
    parser = pyperplan_parser.Parser(str(dfile), str(pfile))
    pdom = parser.parse_domain()
    ptask = grounding.ground(parser.parse_problem(pdom), remove_statics_from_initial_state=True,
                             remove_irrelevant_operators=False)
    theirs = {o.name: o for o in ptask.operators}
    dom, prob = load(ipc_dir, f"{domain}/p02")
    task = instantiate(dom, prob)

    def text(atoms):
        return {"(" + " ".join(a) + ")" for a in atoms}
    for o in task.operators:
        p = theirs[str(o)]
        assert text(task.facts[i] for i in o.pre) == set(p.preconditions)
        assert text(task.facts[i] for i in o.add) <= set(p.add_effects)
