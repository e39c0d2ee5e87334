"""Structural symmetry detection and orbit A* (ocplan.search.symmetry, .orbit)."""
from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest

from ocplan.api import load
from ocplan.pddl.ast import Not, literals
from ocplan.search import Status, solve_task
from ocplan.search.space import check_plan
from ocplan.search.symmetry import (
    _static_predicates, find_object_symmetries, ground_symmetry, symmetric_instantiate,
    vf2_automorphisms,
)
from ocplan.task.instantiate import instantiate
from ocplan.validate.symbolic import validate_symbolic

ROOT = Path(__file__).resolve().parents[2]
IPC = ROOT / "tests" / "data" / "ipc"  # tests/data/README.md


def problem(path: str):
    p = Path(path)
    if not p.is_absolute():
        p = ROOT / p if (ROOT / p).exists() else IPC / p
    if not p.exists():
        pytest.fail(f"test data missing: {p} (see tests/data/README.md)", pytrace=False)
    dom, prob, _, _ = load(None, p)
    return dom, prob


def preserved(dom, prob, group) -> bool:
    """Every element maps the static initial atoms and the goal literals onto themselves."""
    static, _ = _static_predicates(dom)
    statics = {(a.predicate, tuple(t.name for t in a.args)) for a in prob.init
               if a.predicate in static}
    goal = set()
    for lit in literals(prob.goal):
        neg = isinstance(lit, Not)
        atom = lit.atom if neg else lit
        goal.add((neg, atom.predicate, tuple(t.name for t in atom.args)))
    for k in range(group.size):
        m = group.mapping(k)
        if {(p, tuple(m.get(x, x) for x in args)) for p, args in statics} != statics:
            return False
        if {(n, p, tuple(m.get(x, x) for x in args)) for n, p, args in goal} != goal:
            return False
    return True


def test_oc_paper16_group_is_dihedral_sides_times_table_swap():
    dom, prob = problem("domains/oc/paper-16.pddl")
    group = find_object_symmetries(dom, prob)
    assert group.size == 16 and group.full_group
    assert preserved(dom, prob, group)
    moved = set()
    for k in range(group.size):
        moved |= set(group.mapping(k))
    # the sides and the two free table parts move; blocks, on/under, air, hand never
    assert moved == {"left", "right", "front", "back", "tablel", "tablem"}
    assert {"tablel": "tablem", "tablem": "tablel"} in [group.mapping(k) for k in range(16)]
    # a rotation of the four sides preserves isopposite
    assert {"left": "front", "front": "right", "right": "back", "back": "left"} in \
        [group.mapping(k) for k in range(16)]


def test_hybrid_paper16_group():
    dom, prob = problem("domains/hybrid/paper-16.pddl")
    group = find_object_symmetries(dom, prob)
    assert group.size == 4 and preserved(dom, prob, group)
    swap = {"left": "right", "right": "left", "ocleft": "ocright", "ocright": "ocleft",
            "horizleft": "horizright", "horizright": "horizleft"}
    assert swap in [group.mapping(k) for k in range(4)]


@pytest.mark.parametrize("path", ["domains/oc/paper-16.pddl", "domains/hybrid/paper-16.pddl",
                                  "gripper/p01.pddl", "logistics00/p01.pddl", "depot/p01.pddl",
                                  "storage/p02.pddl", "satellite/p01.pddl", "blocks/p02.pddl"])
def test_search_finds_the_same_group_as_vf2_enumeration(path):
    dom, prob = problem(path)
    group = find_object_symmetries(dom, prob)
    reference = vf2_automorphisms(dom, prob, limit=1000)
    assert reference is not None and group.full_group
    assert list(group.elements) == reference
    assert preserved(dom, prob, group)


def test_capped_group_is_a_closed_subgroup():
    dom, prob = problem("gripper/p02.pddl")  # 6 balls, 2 grippers: 1440 elements
    group = find_object_symmetries(dom, prob, max_group=50)
    assert 1 < group.size <= 50 and not group.full_group
    elements = set(group.elements)
    for a in group.elements:
        for b in group.elements:
            assert tuple(a[j] for j in b) in elements
    assert preserved(dom, prob, group)


def test_trivial_group_without_symmetry():
    dom, prob = problem("blocks/p01.pddl")
    task = symmetric_instantiate(dom, prob)
    assert task.symmetry is None and task.symmetry_info["symmetry_group"] == 1


def test_ground_group_maps_operator_structure():
    dom, prob = problem("domains/oc/paper-16.pddl")
    task = instantiate(dom, prob)
    group = find_object_symmetries(dom, prob)
    assert ground_symmetry(task, group, verify=True) is not None


_COSTS: dict = {}


def optimal_cost(dom, prob) -> int:
    """The optimal cost by plain uniform-cost search (cached per problem)."""
    key = (dom.name, prob.name, len(prob.init))
    if key not in _COSTS:
        r = solve_task(instantiate(dom, prob), search="ucs")
        assert r.status is Status.SOLVED_OPTIMALLY
        _COSTS[key] = r.plan.cost
    return _COSTS[key]


def orbit_solve(dom, prob, heuristic="blind", **kw):
    task = symmetric_instantiate(dom, prob, **kw)
    r = solve_task(task, search="astar", heuristic=heuristic)
    return task, r


def assert_valid(dom, prob, task, r):
    ops = {(o.name, o.args): i for i, o in enumerate(task.operators)}
    ids = [ops[(s.action, s.args)] for s in r.plan.steps]
    assert check_plan(task, ids)
    assert validate_symbolic(dom, prob, list(r.plan.steps)).valid


@pytest.mark.parametrize("path,growth,reinstantiated", [
    # logistics and depot: closing them under the whole group adds 67 % and 270 %
    # operators, so the subgroup that keeps the written task is used, unless a
    # closure of any size is allowed
    ("gripper/p01.pddl", None, False), ("logistics00/p01.pddl", None, False), ("depot/p01.pddl", None, False),
    ("logistics00/p01.pddl", math.inf, True), ("depot/p01.pddl", math.inf, True),
    ("storage/p02.pddl", None, False), ("blocks/p01.pddl", None, None), ("zenotravel/p02.pddl", None, False),
])
@pytest.mark.parametrize("heuristic", ["blind", "lmcut"])
def test_orbit_astar_is_optimal_and_its_plans_valid(path, growth, reinstantiated, heuristic, monkeypatch):
    from ocplan.search import symmetry

    if growth is not None:
        monkeypatch.setattr(symmetry, "MAX_CLOSURE_GROWTH", growth)
    dom, prob = problem(path)
    task, r = orbit_solve(dom, prob, heuristic)
    assert task.symmetry_info.get("symmetry_reinstantiated") is reinstantiated
    if reinstantiated is False and "symmetry_closure_operators" in task.symmetry_info:
        assert len(task.operators) == len(instantiate(dom, prob).operators)
        assert 1 < task.symmetry.size < 144
    assert r.status is Status.SOLVED_OPTIMALLY
    assert r.plan.cost == optimal_cost(dom, prob)
    assert_valid(dom, prob, task, r)


def test_orbit_astar_with_a_small_subgroup_is_still_optimal():
    dom, prob = problem("gripper/p01.pddl")
    task, r = orbit_solve(dom, prob, max_group=3)
    assert 1 < task.symmetry.size <= 3
    assert r.plan.cost == optimal_cost(dom, prob)
    assert_valid(dom, prob, task, r)


def test_orbit_reduction_expands_fewer_states():
    dom, prob = problem("gripper/p01.pddl")
    _, orbit = orbit_solve(dom, prob)
    plain = solve_task(instantiate(dom, prob), search="astar", heuristic="blind")
    assert orbit.stats.expanded * 3 < plain.stats.expanded


def test_generated_stacking_instances(tmp_path):
    from ocplan.generate import generate_stacking

    for seed in (1, 2):
        generate_stacking(2, seed, "both", tmp_path)
    for pddl in sorted(tmp_path.glob("*/stacking-*.pddl")):
        dom, prob, _, _ = load(pddl.parent / "domain.pddl", pddl)
        task, r = orbit_solve(dom, prob)
        assert task.symmetry is not None  # at least the free table parts swap
        assert r.status is Status.SOLVED_OPTIMALLY
        assert r.plan.cost == optimal_cost(dom, prob)
        assert_valid(dom, prob, task, r)


def test_hybrid_paper16_proves_16_steps():
    dom, prob = problem("domains/hybrid/paper-16.pddl")
    task, r = orbit_solve(dom, prob)
    assert r.status is Status.SOLVED_OPTIMALLY and len(r.plan) == 16
    assert r.stats.extra["symmetry_group"] == 4
    assert_valid(dom, prob, task, r)


def test_deterministic():
    dom, prob = problem("gripper/p01.pddl")
    runs = [orbit_solve(dom, prob)[1] for _ in range(2)]
    assert runs[0].plan == runs[1].plan
    assert runs[0].stats.expanded == runs[1].stats.expanded
    code = ("from ocplan.api import load;"
            "from ocplan.search.symmetry import symmetric_instantiate;"
            "from ocplan.search import solve_task;"
            f"d,p,_,_=load(None,{str(IPC / 'gripper/p01.pddl')!r});"
            "r=solve_task(symmetric_instantiate(d,p),search='astar',heuristic='blind');"
            "print(r.stats.expanded,[str(s) for s in r.plan])")
    outs = {subprocess.run([sys.executable, "-c", code], env={"PYTHONHASHSEED": seed},
                           capture_output=True, text=True, check=True).stdout
            for seed in ("1", "2")}
    assert len(outs) == 1


def test_plain_solve_does_not_import_networkx():
    problem("gripper/p01.pddl")
    code = ("import sys; from ocplan.api import solve;"
            f"solve({str(IPC / 'gripper/p01.pddl')!r});"
            "print('networkx' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "False"


def test_solve_optimal_picks_lmcut_unless_it_is_costly():
    from ocplan.search import policy

    dom, prob = problem("gripper/p01.pddl")  # cheap LM-cut: straight to LM-cut
    task = symmetric_instantiate(dom, prob)
    r = policy.solve_optimal(task)
    assert r.config["phase"] == "lmcut" and r.plan.cost == optimal_cost(dom, prob)
    assert r.stats.extra["lmcut_work"] < policy.COSTLY_LMCUT_WORK


def test_a_small_task_is_solved_before_symmetry_is_looked_for():
    """ocplan solve --optimal: blind A* on the task as instantiated first; a
    small task ends there and its symmetry is never built."""
    from ocplan.search import policy

    dom, prob = problem("gripper/p02.pddl")  # 1,830 states: within the quick cap

    def never():
        raise AssertionError("symmetry built for a task the quick look solves")

    r = policy.solve_optimal(instantiate(dom, prob), symmetric=never)
    assert r.config["phase"] == "quick blind" and r.status is Status.SOLVED_OPTIMALLY
    assert r.plan.cost == optimal_cost(dom, prob)


def test_past_the_quick_look_the_symmetric_task_is_searched(monkeypatch):
    from ocplan.search import policy

    monkeypatch.setattr(policy, "QUICK_BLIND_STATES", 10)
    dom, prob = problem("gripper/p02.pddl")
    plain = instantiate(dom, prob)
    built = []

    def symmetric():
        built.append(symmetric_instantiate(dom, prob, plain=plain))
        return built[-1]

    r = policy.solve_optimal(plain, symmetric=symmetric)
    assert len(built) == 1 and r.status is Status.SOLVED_OPTIMALLY
    assert r.plan.cost == optimal_cost(dom, prob)
    assert r.config["phase"] == "lmcut after quick blind"
    quick, rest = r.stats.extra["phases"]
    assert (quick["name"], rest["name"]) == ("quick blind", "lmcut")
    assert r.stats.expanded == quick["expanded"] + rest["expanded"]
    # the statistics describe the task searched last: its symmetry and size
    assert r.stats.extra["symmetry_group"] == built[0].symmetry_info["symmetry_group"] > 1
    assert r.stats.extra["operators"] == len(built[0].operators)


def test_the_cheap_heuristic_is_the_one_that_says_most(monkeypatch):
    from ocplan.search import policy
    from ocplan.search.registry import make_heuristic

    # blocks p02: 3 goal facts, an operator adds at most 1 of them: the bound's
    # h(init) = 3 > 1; the goal patterns say more (each goal also needs a pick).
    dom, prob = problem("blocks/p02.pddl")
    task = symmetric_instantiate(dom, prob)
    assert make_heuristic("goalpdb", task)(task.init) > make_heuristic("goalbound", task)(task.init)
    assert policy.cheap_optimal_heuristic(task) == "goalpdb"
    monkeypatch.setattr(policy, "GOAL_PATTERNS", False)
    assert policy.cheap_optimal_heuristic(task) == "goalbound"
    # A goal of one fact: the bound is blind's, and blind runs (breadth-first, no heap).
    dom, prob = problem("gripper/p01.pddl")
    one_goal = prob.replace(goal=literals(prob.goal)[0])
    assert policy.cheap_optimal_heuristic(instantiate(dom, one_goal)) == "blind"


# State caps that stop the first phase on blocks p02 before it solves the task:
# checked every 256 expansions (blind, breadth-first) or 32 evaluations (A*).
PHASE_CAP = {"blind": 300, "goalbound": 60}


@pytest.fixture(params=["blind", "goalbound"])
def cheap(request, monkeypatch):
    """The policy's phase mechanics with either cheap heuristic (blocks p02 would
    get the goal bound, which solves it within a 300-state cap)."""
    from ocplan.search import policy

    monkeypatch.setattr(policy, "cheap_optimal_heuristic", lambda task: request.param)
    return request.param


def test_solve_optimal_blind_phase_then_lmcut(monkeypatch, cheap):
    from ocplan.search import policy

    monkeypatch.setattr(policy, "COSTLY_LMCUT_WORK", 0)  # treat LM-cut as costly
    dom, prob = problem("blocks/p02.pddl")  # no symmetry: the plain searches run
    task = symmetric_instantiate(dom, prob)
    quick = policy.solve_optimal(task)  # small space: blind A* finishes within its cap
    assert quick.config["phase"] == cheap and quick.status is Status.SOLVED_OPTIMALLY
    capped = policy.solve_optimal(task, blind_states=PHASE_CAP[cheap])
    assert capped.config["phase"] == f"lmcut after {cheap}"
    assert capped.status is Status.SOLVED_OPTIMALLY
    assert capped.plan.cost == quick.plan.cost == optimal_cost(dom, prob)
    assert capped.stats.extra[f"{cheap}_phase_expanded"] > 0
    blind, lmcut = capped.stats.extra["phases"]
    assert (blind["name"], lmcut["name"]) == (cheap, "lmcut")
    assert capped.stats.expanded == blind["expanded"] + lmcut["expanded"]
    assert_valid(dom, prob, task, capped)


def test_blind_search_goes_on_when_lmcut_would_cost_too_much_per_state(monkeypatch, cheap):
    from ocplan.search import policy

    monkeypatch.setattr(policy, "COSTLY_LMCUT_WORK", 0)
    dom, prob = problem("blocks/p02.pddl")
    task = symmetric_instantiate(dom, prob)
    measured = policy.lmcut_seconds_per_state(task, samples=5)
    assert 0 < measured < 1
    switched = policy.solve_optimal(task, blind_states=PHASE_CAP[cheap])
    assert switched.stats.extra["phase_switch"].startswith("LM-cut took over")
    monkeypatch.setattr(policy, "lmcut_seconds_per_state", lambda task, h=None: 10.0)  # a monster LM-cut
    kept = policy.solve_optimal(task, blind_states=PHASE_CAP[cheap])
    assert kept.config["phase"] == f"{cheap}-continued after {cheap}"
    assert kept.stats.extra["phase_switch"].startswith(f"{cheap} continued")
    assert kept.status is Status.SOLVED_OPTIMALLY and kept.plan.cost == optimal_cost(dom, prob)
    assert_valid(dom, prob, task, kept)


def test_an_lmcut_phase_that_does_not_finish_its_trial_gives_way_to_blind_search(monkeypatch, cheap):
    from ocplan.search import policy

    monkeypatch.setattr(policy, "COSTLY_LMCUT_WORK", 0)
    monkeypatch.setattr(policy, "LMCUT_TRIAL_MIN_S", 0.0)
    monkeypatch.setattr(policy, "LMCUT_TRIAL_FACTOR", 0.0)  # a trial that ends at its first check
    dom, prob = problem("blocks/p02.pddl")
    task = symmetric_instantiate(dom, prob)
    r = policy.solve_optimal(task, blind_states=PHASE_CAP[cheap])
    assert r.config["phase"] == f"{cheap}-continued after lmcut after {cheap}"
    assert f"had not finished after its 0.0 s trial: {cheap} continued" in r.stats.extra["phase_switch"]
    assert [p["name"] for p in r.stats.extra["phases"]] == [cheap, "lmcut", f"{cheap}-continued"]
    assert r.stats.expanded == sum(p["expanded"] for p in r.stats.extra["phases"])
    assert r.stats.extra[f"{cheap}_phase_expanded"] == r.stats.extra["phases"][0]["expanded"]
    assert r.status is Status.SOLVED_OPTIMALLY and r.plan.cost == optimal_cost(dom, prob)
    assert_valid(dom, prob, task, r)


def test_task_subgroup_keeps_matching_permutations():
    dom, prob = problem("gripper/p02.pddl")
    task = symmetric_instantiate(dom, prob)
    full = task.symmetry
    sub = full.subgroup(10)
    assert 1 < sub.size <= 10 and sub.objects.elements[0] == tuple(range(len(sub.objects.objects)))
    index = {p: k for k, p in enumerate(full.objects.elements)}
    for k, p in enumerate(sub.objects.elements):
        assert sub.fact_perm[k] == full.fact_perm[index[p]]
        assert sub.op_perm[k] == full.op_perm[index[p]]


def test_symmetry_is_a_declared_field_that_replace_drops():
    dom, prob = problem("gripper/p01.pddl")
    task = symmetric_instantiate(dom, prob)
    assert task.symmetry is not None and task.symmetry_info["symmetry_group"] > 1
    assert task.pre_mask is task.with_symmetry(None, {}).pre_mask  # shared, not derived again
    plain = task.replace(init=task.init)
    assert plain == task and plain.symmetry is None and plain.symmetry_info is None
    kept = task.replace(symmetry=task.symmetry, symmetry_info=task.symmetry_info)
    assert kept.symmetry is task.symmetry


def test_blind_search_goes_on_when_lmcut_is_not_expected_to_save_its_cost(monkeypatch, cheap):
    """LM-cut saying no more than the cheap heuristic on the sampled states
    cannot cut the search by its cost per state: no trial."""
    from ocplan.search import policy

    monkeypatch.setattr(policy, "COSTLY_LMCUT_WORK", 0)
    monkeypatch.setattr(policy, "lmcut_gain", lambda task, lmcut, h: 0.0)
    dom, prob = problem("blocks/p02.pddl")
    task = symmetric_instantiate(dom, prob)
    kept = policy.solve_optimal(task, blind_states=PHASE_CAP[cheap])
    assert kept.config["phase"] == f"{cheap}-continued after {cheap}"
    assert "should cut the expansions about 1x" in kept.stats.extra["phase_switch"]
    assert kept.status is Status.SOLVED_OPTIMALLY and kept.plan.cost == optimal_cost(dom, prob)
    assert_valid(dom, prob, task, kept)


def test_the_expected_cut_is_the_growth_per_f_raised_to_the_gain():
    from ocplan.search import policy
    from ocplan.search.result import SearchResult, SearchStats

    def capped(expanded, h0, f):
        return SearchResult(Status.STATE_LIMIT, None,
                            SearchStats(expanded, 0, 0, extra={"initial_h": h0, "f_reached": f}),
                            {})

    assert policy.expected_lmcut_cut(capped(1000, 4, 7), 2.0) == pytest.approx(100.0)
    assert policy.expected_lmcut_cut(capped(1000, 4, 4), 2.0) is None  # still at its first f
    assert policy.expected_lmcut_cut(capped(1000, 4, 7), -1.0) == 1.0
