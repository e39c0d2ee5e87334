"""The default on tasks with action costs: the anytime loop of
``ocplan.search.policy.solve_anytime`` and its search
(``ocplan.search.anytime``)."""
import json
from pathlib import Path

import pytest

from ocplan import api, exitcodes
from ocplan.search import Status, policy, solve_task
from ocplan.search.anytime import bounded_lazy_search, cost_view, operator_ids
from ocplan.search.budget import Budget
from ocplan.search.heuristics.relaxation import HFFHeuristic
from ocplan.search.policy import _lazy_default, solve_default

from search_randomtasks import random_task
from search_reference import optimal_cost, replay
from search_toytasks import chain_task, detour_task, grid_task, zero_cost_task

SAT = Path(__file__).resolve().parent.parent / "data" / "sat"
ELEVATORS = SAT / "elevators-sat08-strips" / "p01.pddl"
PARCPRINTER = SAT / "parcprinter-sat11-strips" / "p01.pddl"
# The improving iterations capped in stored states, far below their time
# budget: the runs are deterministic.
STATES = 3000


@pytest.fixture(scope="module")
def elevators():
    return api.instantiate(None, ELEVATORS)


@pytest.fixture(scope="module")
def elevators_result(elevators):
    return solve_default(elevators, improve_states=STATES)


@pytest.fixture(scope="module")
def elevators_ff(elevators):
    """With the plain default first (cost 81), the second iteration improves
    within the state cap (lama's first plan, 71, is not beaten there)."""
    saved = policy.FIRST_SEARCH
    policy.FIRST_SEARCH = "default"
    try:
        return solve_default(elevators, improve_states=STATES)
    finally:
        policy.FIRST_SEARCH = saved


def test_data_copies_are_listed_in_the_manifest():
    listed = {tuple(line.split(",")[:2]) for line in
              (SAT / "manifest.csv").read_text().splitlines()[1:]}
    on_disk = {(p.parent.name, p.name) for p in SAT.glob("*/*.pddl")}
    assert listed == on_disk


def test_cost_views_share_ids_and_change_costs_only(elevators):
    one, plus = cost_view(elevators, "one"), cost_view(elevators, "plusone")
    assert one.unit_cost and not plus.unit_cost and not elevators.unit_cost
    assert set(one.cost) == {1}
    assert plus.cost == [c + 1 for c in elevators.cost]
    for view in (one, plus):
        assert view.pre_mask is elevators.pre_mask and view.facts is elevators.facts
        assert [(o.name, o.args) for o in view.operators] == \
            [(o.name, o.args) for o in elevators.operators]
    assert cost_view(elevators, "one") is one  # made once


def test_first_iteration_ignores_costs(elevators, elevators_result):
    assert policy.FIRST_SEARCH == "lama" and policy.FIRST_COST_VIEW == "one"
    plain = solve_task(cost_view(elevators, "one"), "lama")
    first = elevators_result.stats.extra["iterations"][0]
    assert first["config"] == "lama hff+lmcount costs=one"
    assert first["expanded"] == plain.stats.expanded
    assert first["length"] <= len(plain.plan)  # shortened by action elimination only
    # The unit-cost plan, costed with the real costs.
    ops = operator_ids(elevators, plain.plan)
    assert first["cost"] <= sum(elevators.cost[o] for o in ops)


def test_the_plain_default_can_be_the_first_iteration(elevators, elevators_ff):
    plain = _lazy_default(cost_view(elevators, "one"))
    first = elevators_ff.stats.extra["iterations"][0]
    assert first["config"] == "lazy_gbfs hff costs=one (ff)"
    assert first["expanded"] == plain.stats.expanded


def test_the_returned_plan_is_the_cheapest_found(elevators, elevators_result):
    r = elevators_result
    its = r.stats.extra["iterations"]
    assert r.plan.cost == min(it["cost"] for it in its if it["cost"] is not None)
    assert its[r.config["iteration"] - 1]["cost"] == r.plan.cost
    assert r.status is Status.SOLVED and replay(elevators, r.plan)


@pytest.mark.parametrize("n", [6, 9])
def test_later_iterations_beat_the_unit_cost_plan(n):
    task = chain_task(n, shortcut_cost=3 * n)  # unit costs: the one-step jump
    r = solve_default(task)
    first, *later = r.stats.extra["iterations"]
    assert first["cost"] == 3 * n and first["length"] == 1
    assert r.plan.cost == n - 1 and r.config["iteration"] > 1
    assert r.status is Status.SOLVED_OPTIMALLY and later[-1]["status"] == "unsolvable"


def test_later_iterations_only_improve_and_the_best_is_returned(elevators, elevators_ff):
    r = elevators_ff
    its = r.stats.extra["iterations"]
    costs = [it["cost"] for it in its if it["cost"] is not None]
    assert len(costs) >= 2, its  # elevators p01: the second iteration improves
    assert all(b < a for a, b in zip(costs, costs[1:]))  # each found plan beats the last
    assert r.plan.cost == min(costs)
    n = r.config["iteration"]
    assert its[n - 1]["cost"] == r.plan.cost and n > 1
    assert r.config["search"] == "anytime" and r.config["phase"] == its[n - 1]["config"]
    assert r.status is Status.SOLVED  # not proven
    assert r.stats.extra["anytime_stop"] == "state budget"
    assert replay(elevators, r.plan)
    assert r.stats.expanded == sum(it["expanded"] for it in its)


def test_every_iterations_plan_is_valid(elevators, monkeypatch):
    seen = []
    real = policy._recost

    def recording(task, plan):
        out = real(task, plan)
        seen.append((plan, out))
        return out

    monkeypatch.setattr(policy, "_recost", recording)
    monkeypatch.setattr(policy, "FIRST_SEARCH", "default")  # more than one plan
    r = solve_default(elevators, improve_states=STATES)
    assert len(seen) >= 2
    assert len(seen) == sum(it["cost"] is not None for it in r.stats.extra["iterations"])
    for raw, shortened in seen:
        assert replay(elevators, raw) and replay(elevators, shortened)
        assert shortened.cost <= sum(elevators.cost[o] for o in operator_ids(elevators, raw))


def test_deterministic(elevators, elevators_result):
    again = solve_default(elevators, improve_states=STATES)
    assert again.plan == elevators_result.plan
    assert [(it["cost"], it["expanded"]) for it in again.stats.extra["iterations"]] == \
        [(it["cost"], it["expanded"]) for it in elevators_result.stats.extra["iterations"]]


@pytest.mark.parametrize("make", [detour_task, chain_task, zero_cost_task])
def test_an_emptied_open_list_proves_the_plan_optimal(make):
    task = make()
    r = solve_default(task)
    assert r.status is Status.SOLVED_OPTIMALLY and replay(task, r.plan)
    assert r.plan.cost == optimal_cost(task)
    assert r.stats.extra["anytime_stop"] == "proven optimal"


@pytest.mark.parametrize("seed", range(40))
def test_random_costed_tasks_sound_and_optimal_when_proven(seed):
    task = random_task(seed, costs=True, zero_costs=seed % 2 == 1)
    best = optimal_cost(task)
    r = solve_default(task, improve_states=5000)
    if best is None:
        assert r.plan is None
        return
    assert r.plan is not None and replay(task, r.plan)
    assert r.plan.cost >= best
    if r.status is Status.SOLVED_OPTIMALLY:
        assert r.plan.cost == best


@pytest.mark.parametrize("seed", range(20))
def test_bounded_search_prunes_at_the_bound(seed):
    task = random_task(seed, costs=True)
    best = optimal_cost(task)
    if best is None:
        return
    h = HFFHeuristic(cost_view(task, "plusone"))
    at_optimum = bounded_lazy_search(task, h, Budget(), weight=1, bound=best)
    assert at_optimum.status is Status.UNSOLVABLE and at_optimum.plan is None
    above = bounded_lazy_search(task, h, Budget(), weight=2, bound=best + 1)
    assert above.status is Status.SOLVED and above.plan.cost == best


def test_unit_cost_tasks_get_the_plain_default(ipc_dir):
    for task in (grid_task(5), detour_task(unit=True)):
        a, b = solve_default(task), _lazy_default(task)
        assert a.plan == b.plan and a.config == b.config and "iteration" not in a.config
    for name in ("blocks/p03", "gripper/p02", "logistics00/p02"):
        d, p = name.split("/")
        task = api.instantiate(ipc_dir / d / "domain.pddl", ipc_dir / d / f"{p}.pddl")
        assert task.unit_cost
        a, b = solve_default(task), _lazy_default(task)
        assert a.plan == b.plan and a.stats.expanded == b.stats.expanded
        assert "iterations" not in a.stats.extra


def test_parcprinter_first_plan_comes_from_unit_costs():
    # Cost-based hFF finds nothing here within seconds; unit costs at once.
    r = api.solve(PARCPRINTER, time_limit=3)
    assert r.status is Status.SOLVED and r.plan is not None
    its = r.statistics["iterations"]
    assert its[0]["cost"] is not None and its[0]["seconds"] < 2
    assert r.cost == min(it["cost"] for it in its if it["cost"] is not None)
    assert r.statistics["anytime_stop"] == "time limit"
    from ocplan.validate import validate_solution
    assert validate_solution(r).valid


def _run_cli(tmp_path, capsys, time_limit=None):
    from ocplan.solve_command import run_solve

    plan_file = tmp_path / "plan.txt"
    code = run_solve(str(ELEVATORS), None, None, None, False, None, time_limit, None,
                     str(plan_file), True, True, False, False, True)
    return code, json.loads(capsys.readouterr().out), plan_file


def test_time_limited_run_returns_the_incumbent_with_exit_0(tmp_path, capsys):
    code, data, plan_file = _run_cli(tmp_path, capsys, time_limit=2.0)
    assert code == exitcodes.SUCCESS
    assert data["status"] == "solved" and data["optimal"] is False
    st = data["statistics"]
    assert st["anytime_stop"] == "time limit" and st["total_s"] < 2.0 + api.SEARCH_GRACE_S
    n = data["config"]["iteration"]
    assert st["iterations"][n - 1]["cost"] == data["cost"]
    assert data["validation"]["valid"] is True
    text = plan_file.read_text()
    assert f"; cost = {data['cost']} (general cost)" in text
    assert sum(1 for line in text.splitlines() if line.startswith("(")) == len(data["plan"])


def test_an_interrupted_improvement_keeps_the_earlier_plan(elevators, monkeypatch):
    from ocplan.search import anytime
    from ocplan.timelimit import OutOfTime

    def interrupted(*args, **kwargs):
        raise OutOfTime()  # as ocplan.api's backstop timer does inside a search

    monkeypatch.setattr(anytime, "bounded_lazy_search", interrupted)
    r = solve_default(elevators, time_limit=30)
    assert r.status is Status.SOLVED and replay(elevators, r.plan)
    assert r.config["iteration"] == 1 and r.stats.extra["anytime_stop"] == "time limit"
    assert len(r.stats.extra["iterations"]) == 1
