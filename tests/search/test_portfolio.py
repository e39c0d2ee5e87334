"""The default configuration: lazy GBFS + hFF, FF's relaxed plans, then hadd supporters."""
from ocplan.search import Status
from ocplan.search.policy import solve_default

from search_reference import replay
from search_toytasks import counter_task, detour_task, grid_task


def test_easy_task_is_solved_in_the_ff_phase():
    task = grid_task(5)
    r = solve_default(task)
    assert r.status is Status.SOLVED and replay(task, r.plan)
    assert r.config["phase"] == "ff"
    assert r.config["search"] == "lazy_gbfs" and r.config["heuristic"] == "hff"


def test_second_phase_takes_over_when_the_first_stores_too_many_states():
    task = counter_task(9)  # one plan, 511 steps: the search stores > 511 states
    r = solve_default(task, ff_phase_states=100)
    assert r.status is Status.SOLVED and replay(task, r.plan) and len(r.plan) == 511
    assert r.config["phase"] == "hadd after ff"
    # The statistics cover both phases.
    assert r.stats.extra["ff_phase_expanded"] > 0
    assert r.stats.expanded > r.stats.extra["ff_phase_expanded"]


def test_action_costs_run_the_anytime_loop_from_unit_costs():
    # (tests/search/test_anytime.py has the details.)
    task = detour_task(unit=False)
    r = solve_default(task)
    assert r.solved and replay(task, r.plan)
    assert r.config["search"] == "anytime"
    assert r.stats.extra["iterations"][0]["config"] == "lama hff+lmcount costs=one"


def test_time_limit_covers_both_phases():
    task = counter_task(16)  # 65535 steps: not solved in 0.3 s
    r = solve_default(task, time_limit=0.3, ff_phase_states=50)
    assert r.status is Status.TIMEOUT
    assert r.stats.search_seconds < 2.0


def test_api_default_is_the_portfolio_and_explicit_options_are_one_search(tmp_path):
    from ocplan import api

    ipc_free = "(define (domain d) (:requirements :strips) (:predicates (p) (q))" \
               " (:action a :parameters () :precondition (p) :effect (q)))"
    (tmp_path / "domain.pddl").write_text(ipc_free)
    (tmp_path / "p.pddl").write_text("(define (problem x) (:domain d) (:init (p)) (:goal (q)))")
    default = api.solve(tmp_path / "p.pddl")
    assert default.config["phase"] == "ff" and default.config["search"] == "lazy_gbfs"
    explicit = api.solve(tmp_path / "p.pddl", search="lazy_gbfs", heuristic="hff")
    assert "phase" not in explicit.config
    assert [str(s) for s in default.plan] == [str(s) for s in explicit.plan] == ["(a)"]


def test_two_phases_report_each_phase_and_their_sum():
    task = counter_task(9)
    r = solve_default(task, ff_phase_states=100)
    ff, hadd = r.stats.extra["phases"]
    assert (ff["name"], hadd["name"]) == ("ff", "hadd")
    assert ff["expanded"] == r.stats.extra["ff_phase_expanded"] > 0
    for counter in ("expanded", "generated", "evaluated"):
        assert getattr(r.stats, counter) == ff[counter] + hadd[counter]
    assert r.stats.search_seconds >= ff["seconds"]


def test_one_phase_is_listed_too():
    r = solve_default(grid_task(5))
    (only,) = r.stats.extra["phases"]
    assert only["name"] == r.config["phase"] == "ff" and only["expanded"] == r.stats.expanded


def test_the_state_cap_status_stays_inside_the_policies(monkeypatch):
    from ocplan.search import policy, solve_task
    from ocplan.exitcodes import STATUS_EXIT as _STATUS_EXIT

    # Every status but the internal one has an exit code.
    assert {s.value for s in Status} - set(_STATUS_EXIT) == {Status.STATE_LIMIT.value}
    task = counter_task(16)
    assert solve_task(task, "bfs", max_states=300).status is Status.MEMOUT
    monkeypatch.setattr(policy, "COSTLY_LMCUT_WORK", 0)  # blind first, capped
    capped = [solve_default(task, time_limit=0.2, ff_phase_states=50),
              policy.solve_optimal(task, time_limit=0.2, blind_states=50)]
    # Both hit their first phase's cap and went on; the internal status never
    # leaves.  (The optimal policy's LM-cut trial and the blind search after it
    # may prove this small task's optimum within the limit.)
    assert all(len(r.stats.extra["phases"]) >= 2 for r in capped)
    assert capped[0].status is Status.TIMEOUT
    assert capped[1].status in (Status.TIMEOUT, Status.SOLVED_OPTIMALLY)
