"""Differential test: ocplan's join-based instantiation against a naive
cartesian-product fix point, on random small typed domains."""
import pytest

from ocplan.task.instantiate import instantiate
from task_naive import naive_reachable
from task_randomdomains import random_task


def _as_atoms(task, op):
    f = task.facts
    return {"pre": {f[i] for i in op.pre}, "pre_neg": {f[i] for i in op.pre_neg},
            "add": {f[i] for i in op.add}, "delete": {f[i] for i in op.delete}}


@pytest.mark.parametrize("seed", range(300))
def test_same_operators_as_naive_instantiation(seed):
    domain, problem = random_task(seed)
    task = instantiate(domain, problem, prune_mutex=False)
    expected = naive_reachable(domain, problem)
    got = {(o.name, o.args): _as_atoms(task, o) for o in task.operators}
    assert len(got) == len(task.operators), "duplicate operators"
    assert sorted(got) == sorted(expected)
    for key in expected:
        assert got[key] == expected[key], key
    costs = {s.name: s.cost for s in domain.schemas}
    assert all(o.cost == costs[o.name] for o in task.operators)
