"""ocplan as a unified-planning engine (ocplan.up).

unified-planning is in the ``test`` extra, so it is imported plainly: a
missing install fails here rather than skipping.  Every example problem of
unified-planning's test package whose kind the engine supports is solved
(satisficing and optimal) and each plan is checked by unified-planning's own
sequential plan validator; the examples are all small (none is skipped for
size: the whole file runs in a few seconds).  Examples of other kinds are
refused by unified-planning's kind check.  That the optimal costs equal Fast
Downward's is bench/up_examples.py (up-fast-downward is a ``bench`` extra).
"""
from __future__ import annotations

import io
import warnings

import pytest
import unified_planning.exceptions
from unified_planning.engines import PlanGenerationResultStatus as PGS
from unified_planning.engines import ValidationResultStatus as VRS
from unified_planning.shortcuts import (
    BoolType, Fluent, InstantaneousAction, Int, IntType, MinimizeActionCosts, Object,
    OneshotPlanner, PlanValidator, Problem, UserType, get_environment,
)
from unified_planning.test.examples import get_example_problems

import ocplan.up
from ocplan.up import OcplanEngine

get_environment().credits_stream = None

EXAMPLES = get_example_problems()
FITTING = sorted(n for n, e in EXAMPLES.items() if OcplanEngine.supports(e.problem.kind))
# Kinds ocplan does not support, one example of each: numeric fluents,
# time, object-valued fluents, state invariants, undefined initial values,
# hierarchical tasks, real action costs, oversubscription, processes.
REFUSED = ["counter", "basic_tils", "matchcellar", "robot_fluent_of_user_type",
           "robot_loader_weak_bridge", "basic_undef_bool", "htn-go",
           "locations_connected_cost_minimize", "basic_oversubscription", "1d_movement"]


def up_validate(problem, plan):
    with PlanValidator(name="sequential_plan_validator") as validator:
        return validator.validate(problem, plan)


def test_the_fitting_examples_are_the_classical_ones():
    assert len(FITTING) >= 15, FITTING
    for name in ("basic", "basic_conditional", "basic_exists", "basic_forall", "basic_with_costs",
                 "hierarchical_blocks_world", "safe_road", "robot_loader_adv"):
        assert name in FITTING
    assert not set(REFUSED) & set(FITTING)


def test_registered_by_import():
    assert "ocplan" in get_environment().factory.engines
    with OneshotPlanner(name="ocplan") as planner:
        assert isinstance(planner, OcplanEngine) and planner.name == "ocplan"
    with PlanValidator(name="ocplan") as validator:
        assert isinstance(validator, OcplanEngine)
    ocplan.up.register()  # a second time: nothing changes
    assert get_environment().factory.engines.count("ocplan") == 1


@pytest.mark.parametrize("name", FITTING)
def test_example_solved_and_validated(name):
    example = EXAMPLES[name]
    problem = example.problem
    with OneshotPlanner(name="ocplan") as planner:
        result = planner.solve(problem)
    if not example.solvable:
        assert result.status in (PGS.UNSOLVABLE_PROVEN, PGS.UNSOLVABLE_INCOMPLETELY)
        return
    assert result.status in (PGS.SOLVED_SATISFICING, PGS.SOLVED_OPTIMALLY), result.log_messages
    assert result.engine_name == "ocplan"
    # the plan's actions are the problem's own
    assert all(problem.action(ai.action.name) is ai.action for ai in result.plan.actions)
    assert up_validate(problem, result.plan).status is VRS.VALID
    with PlanValidator(name="ocplan") as validator:
        assert validator.validate(problem, result.plan).status is VRS.VALID
    assert all(isinstance(k, str) and isinstance(v, str) for k, v in result.metrics.items())
    assert "expanded" in result.metrics and "total_s" in result.metrics


@pytest.mark.parametrize("name", FITTING)
def test_example_solved_optimally(name):
    example = EXAMPLES[name]
    problem = example.problem
    with OneshotPlanner(name="ocplan", params={"optimal": True}) as planner:
        result = planner.solve(problem)
    if not example.solvable:
        assert result.status is PGS.UNSOLVABLE_PROVEN
        return
    assert result.status is PGS.SOLVED_OPTIMALLY, result.log_messages
    checked = up_validate(problem, result.plan)
    assert checked.status is VRS.VALID
    if example.optimum is not None:
        assert list(checked.metric_evaluations.values()) == [example.optimum]
    # with a quality metric, the optimality guarantee asks for the same
    if problem.quality_metrics:
        with OneshotPlanner(name="ocplan", optimality_guarantee="SOLVED_OPTIMALLY") as planner:
            again = planner.solve(problem)
        assert again.status is PGS.SOLVED_OPTIMALLY
        assert up_validate(problem, again.plan).metric_evaluations == checked.metric_evaluations


@pytest.mark.parametrize("name", FITTING)
def test_example_plans_judged_as_unified_planning_does(name):
    example = EXAMPLES[name]
    with PlanValidator(name="ocplan") as validator:
        for plan in example.valid_plans:
            assert validator.validate(example.problem, plan).status is VRS.VALID, plan
        for plan in example.invalid_plans:
            assert validator.validate(example.problem, plan).status is VRS.INVALID, plan


@pytest.mark.parametrize("name", REFUSED)
def test_other_kinds_refused_by_the_kind_check(name):
    problem = EXAMPLES[name].problem
    assert not OcplanEngine.supports(problem.kind)
    # an engine made directly keeps unified-planning's default: an error
    with pytest.raises(unified_planning.exceptions.UPException) as info:
        OcplanEngine().solve(problem)
    assert type(info.value).__module__.startswith("unified_planning.")
    assert "cannot establish whether ocplan can solve" in str(info.value)
    with pytest.raises(unified_planning.exceptions.UPUsageError):
        OcplanEngine().validate(problem, unified_planning.plans.SequentialPlan([]))
    # by name, unified-planning only warns; the engine answers UNSUPPORTED_PROBLEM
    with OneshotPlanner(name="ocplan") as planner:
        with pytest.warns(UserWarning, match="cannot establish whether ocplan"):
            result = planner.solve(problem)
    assert result.status is PGS.UNSUPPORTED_PROBLEM and result.plan is None
    assert "does not support" in result.log_messages[-1].message


def _corridor(n: int = 4):
    """A corridor of n rooms with names PDDLWriter has to rename, move costs
    from a static integer fluent."""
    room = UserType("Room Type")
    at = Fluent("at", BoolType(), r=room)
    adjacent = Fluent("adjacent", BoolType(), a=room, b=room)
    length = Fluent("length", IntType(), a=room, b=room)
    move = InstantaneousAction("move!", frm=room, to=room)
    move.add_precondition(at(move.frm))
    move.add_precondition(adjacent(move.frm, move.to))
    move.add_effect(at(move.frm), False)
    move.add_effect(at(move.to), True)
    problem = Problem("corridor")
    problem.add_fluent(at, default_initial_value=False)
    problem.add_fluent(adjacent, default_initial_value=False)
    problem.add_fluent(length, default_initial_value=1)
    problem.add_action(move)
    rooms = [problem.add_object(Object(f"{i} Room", room)) for i in range(n)]  # renamed
    for a, b in zip(rooms, rooms[1:]):
        problem.set_initial_value(adjacent(a, b), True)
        problem.set_initial_value(adjacent(b, a), True)
        problem.set_initial_value(length(a, b), 3)
    problem.set_initial_value(at(rooms[0]), True)
    problem.add_goal(at(rooms[-1]))
    problem.add_quality_metric(MinimizeActionCosts({move: length(move.frm, move.to)}))
    return problem, move, rooms


def test_renamed_names_map_back_to_the_problem_objects():
    problem, move, rooms = _corridor()
    with OneshotPlanner(name="ocplan", optimality_guarantee="SOLVED_OPTIMALLY") as planner:
        result = planner.solve(problem)
    assert result.status is PGS.SOLVED_OPTIMALLY
    steps = [(ai.action, tuple(p.object() for p in ai.actual_parameters))
             for ai in result.plan.actions]
    assert steps == [(move, (a, b)) for a, b in zip(rooms, rooms[1:])]
    checked = up_validate(problem, result.plan)
    assert checked.status is VRS.VALID and list(checked.metric_evaluations.values()) == [9]
    assert result.metrics["cost"] == "9"
    with PlanValidator(name="ocplan") as validator:
        mine = validator.validate(problem, result.plan)
    assert mine.status is VRS.VALID and mine.metric_evaluations == checked.metric_evaluations
    # a wrong plan: the second step is not applicable
    broken = unified_planning.plans.SequentialPlan(
        [result.plan.actions[0], result.plan.actions[0]])
    with PlanValidator(name="ocplan") as validator:
        bad = validator.validate(problem, broken)
    assert bad.status is VRS.INVALID and bad.inapplicable_action is broken.actions[1]
    assert up_validate(problem, broken).status is VRS.INVALID


def _unsolvable():
    x, y = Fluent("x"), Fluent("y")
    a = InstantaneousAction("a")
    a.add_precondition(y)
    a.add_effect(x, True)
    problem = Problem("unsolvable")
    problem.add_fluent(x, default_initial_value=False)
    problem.add_fluent(y, default_initial_value=False)
    problem.add_action(a)
    problem.add_goal(x)
    return problem


@pytest.mark.parametrize("optimal", [False, True])
def test_unsolvable_proven(optimal):
    with OneshotPlanner(name="ocplan", params={"optimal": optimal}) as planner:
        result = planner.solve(_unsolvable())
    assert result.status is PGS.UNSOLVABLE_PROVEN and result.plan is None


def test_timeout_is_ocplans_time_limit():
    with OneshotPlanner(name="ocplan") as planner:
        result = planner.solve(_corridor(6)[0], timeout=0.0)
    assert result.status is PGS.TIMEOUT and result.plan is None
    with OneshotPlanner(name="ocplan") as planner:
        # (the default's anytime loop on action costs may prove its plan optimal)
        assert planner.solve(_corridor(6)[0], timeout=30).status in (PGS.SOLVED_SATISFICING,
                                                                     PGS.SOLVED_OPTIMALLY)


def test_log_messages_and_output_stream():
    out = io.StringIO()
    with OneshotPlanner(name="ocplan", params={"optimal": True}) as planner:
        result = planner.solve(EXAMPLES["robot_loader"].problem, output_stream=out)
    assert any("solved-optimally" in m.message for m in result.log_messages)
    assert "[INFO] solved-optimally" in out.getvalue()


def test_parameters():
    with OneshotPlanner(name="ocplan", params={"search": "astar", "heuristic": "blind"}) as p:
        result = p.solve(EXAMPLES["robot_loader_adv"].problem)
    assert result.status is PGS.SOLVED_OPTIMALLY
    assert "heuristic=blind" in result.metrics["configuration"]
    with pytest.raises(unified_planning.exceptions.UPUsageError, match="unknown parameter"):
        OneshotPlanner(name="ocplan", params={"heurstic": "hff"})


def test_what_ocplans_front_end_refuses_is_unsupported_problem():
    """A negative action cost fits the kind (unified-planning does not tell
    signs apart), but ocplan reads only non-negative costs."""
    problem, move, _ = _corridor()
    problem.clear_quality_metrics()
    problem.add_quality_metric(MinimizeActionCosts({move: Int(-1)}))
    assert OcplanEngine.supports(problem.kind)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the kind check passes
        with OneshotPlanner(name="ocplan") as planner:
            result = planner.solve(problem)
    assert result.status is PGS.UNSUPPORTED_PROBLEM
    assert "non-negative" in result.log_messages[-1].message
