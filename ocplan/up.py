"""ocplan as a unified-planning engine: a oneshot planner and a plan validator.

    import ocplan.up                      # registers the engine as "ocplan"
    from unified_planning.shortcuts import OneshotPlanner, PlanValidator

    with OneshotPlanner(name="ocplan") as planner:
        result = planner.solve(problem)           # a PlanGenerationResult
    with OneshotPlanner(name="ocplan", optimality_guarantee="SOLVED_OPTIMALLY") as planner:
        best = planner.solve(problem, timeout=60)
    with PlanValidator(name="ocplan") as validator:
        print(validator.validate(problem, result.plan).status)

The problem goes through unified-planning's ``PDDLWriter`` (into a temporary
directory: the text is kept there, as a planner run from the command line
would see it), then through ocplan's own parser, instantiation and search
(``ocplan.api.solve``); the plan's PDDL names are mapped back to the
problem's actions and objects with the writer's name map (the writer renames
what is not a valid PDDL name).  Validation uses ocplan's symbolic validator
(``ocplan.validate.symbolic``) on the same text.

What the engine accepts (``OcplanEngine.supported_kind``) is what ocplan's
PDDL front end reads: classical action-based problems with flat or
hierarchical typing, negative, disjunctive, existential and universal
conditions, equality, conditional and ``forall`` effects, and action costs
(``MinimizeActionCosts`` with integer constants or static integer fluents)
or ``MinimizeSequentialPlanLength``.  unified-planning's own kind check
refuses the rest before ocplan sees it.

unified-planning is imported here only; the rest of ocplan does not need it.
The engine is also registered in any other environment with
``register(env)``, or by an ``up.ini`` file (see the README).
"""
from __future__ import annotations

import os
import tempfile
import time
from typing import IO, Any, Callable, Optional

import unified_planning as up
from unified_planning.engines import (
    Credits,
    Engine,
    LogLevel,
    LogMessage,
    PlanGenerationResult,
    PlanGenerationResultStatus,
    ValidationResult,
    ValidationResultStatus,
)
from unified_planning.engines.mixins.oneshot_planner import OneshotPlannerMixin, OptimalityGuarantee
from unified_planning.engines.mixins.plan_validator import PlanValidatorMixin
from unified_planning.engines.results import FailedValidationReason
from unified_planning.io import PDDLWriter
from unified_planning.model import ProblemKind
from unified_planning.plans import ActionInstance, PlanKind, SequentialPlan

ENGINE_NAME = "ocplan"

_CREDITS = Credits(
    name="ocplan",
    author="the ocplan authors",
    contact="see the project's README",
    website="see the project's README",
    license="MIT",
    short_description="a pure-Python PDDL planner (STRIPS and ADL, satisficing and optimal)",
    long_description="ocplan parses the PDDL that unified-planning writes, instantiates it and "
                     "searches it in Python: lazy GBFS with hFF by default, A* with LM-cut, "
                     "the goal bound, blind or hmax (and symmetry reduction) for optimal plans.",
)


def _status_map() -> dict:
    from ocplan.search.result import Status

    return {
        Status.SOLVED: PlanGenerationResultStatus.SOLVED_SATISFICING,
        Status.SOLVED_OPTIMALLY: PlanGenerationResultStatus.SOLVED_OPTIMALLY,
        Status.UNSOLVABLE: PlanGenerationResultStatus.UNSOLVABLE_PROVEN,
        Status.UNSOLVED_INCOMPLETE: PlanGenerationResultStatus.UNSOLVABLE_INCOMPLETELY,
        Status.TIMEOUT: PlanGenerationResultStatus.TIMEOUT,
        Status.MEMOUT: PlanGenerationResultStatus.MEMOUT,
        Status.STATE_LIMIT: PlanGenerationResultStatus.MEMOUT,  # as ocplan's solve_task reports it
    }


class _Translation:
    """A unified-planning problem written as PDDL and read back by ocplan's
    parser; ``item`` maps a PDDL name back to the problem's element."""

    def __init__(self, problem: "up.model.Problem") -> None:
        from ocplan.pddl.parser import parse_domain, parse_problem

        self.writer = PDDLWriter(problem)
        with tempfile.TemporaryDirectory(prefix="ocplan-up-") as folder:
            self.domain_file = os.path.join(folder, "domain.pddl")
            self.problem_file = os.path.join(folder, "problem.pddl")
            self.writer.write_domain(self.domain_file)
            self.writer.write_problem(self.problem_file)
            with open(self.domain_file, encoding="utf-8") as f:
                self.domain_text = f.read()
            with open(self.problem_file, encoding="utf-8") as f:
                self.problem_text = f.read()
        self.domain = parse_domain(self.domain_text, "domain.pddl")
        self.problem = parse_problem(self.problem_text, "problem.pddl", self.domain)
        self.up_problem = problem

    def item(self, name: str):
        return self.writer.get_item_named(name)

    def action_instance(self, action: str, args) -> ActionInstance:
        """A ground step of ocplan's plan (PDDL names) as an ActionInstance
        of the user's action and objects."""
        em = self.up_problem.environment.expression_manager
        return ActionInstance(self.item(action),
                              tuple(em.ObjectExp(self.item(a)) for a in args))

    def step(self, ai: ActionInstance) -> tuple[str, ...]:
        """An ActionInstance of the user's problem as a step in PDDL names."""
        names = [self.writer.get_pddl_name(ai.action)]
        for p in ai.actual_parameters:
            if not p.is_object_exp():
                raise up.exceptions.UPUsageError(
                    f"{ENGINE_NAME}: action parameter {p} of {ai} is not an object")
            names.append(self.writer.get_pddl_name(p.object()))
        return tuple(names)


class OcplanEngine(Engine, OneshotPlannerMixin, PlanValidatorMixin):
    """ocplan as a unified-planning oneshot planner and plan validator.

    Parameters (``OneshotPlanner(name="ocplan", params={...})``): ``search``,
    ``heuristic``, ``weight``, ``optimal`` (as ``ocplan.api.solve``; an
    ``optimality_guarantee`` of ``SOLVED_OPTIMALLY`` sets ``optimal``),
    ``memory_limit_mb`` and ``eliminate`` (shorten satisficing plans,
    default True)."""

    def __init__(self, search: Optional[str] = None, heuristic: Optional[str] = None,
                 weight: Optional[float] = None, optimal: bool = False,
                 memory_limit_mb: Optional[float] = None, eliminate: bool = True,
                 **kwargs: Any) -> None:
        Engine.__init__(self)
        OneshotPlannerMixin.__init__(self)
        PlanValidatorMixin.__init__(self)
        if kwargs:
            raise up.exceptions.UPUsageError(
                f"{ENGINE_NAME}: unknown parameter(s) {', '.join(sorted(kwargs))}; known: "
                "search, heuristic, weight, optimal, memory_limit_mb, eliminate")
        self.search = search
        self.heuristic = heuristic
        self.weight = weight
        self.optimal = optimal
        self.memory_limit_mb = memory_limit_mb
        self.eliminate = eliminate

    @property
    def name(self) -> str:
        return ENGINE_NAME

    @staticmethod
    def get_credits(**kwargs) -> Optional[Credits]:
        return _CREDITS

    @staticmethod
    def supported_kind() -> ProblemKind:
        kind = ProblemKind(version=2)
        kind.set_problem_class("ACTION_BASED")
        kind.set_typing("FLAT_TYPING")
        kind.set_typing("HIERARCHICAL_TYPING")
        kind.set_conditions_kind("NEGATIVE_CONDITIONS")
        kind.set_conditions_kind("DISJUNCTIVE_CONDITIONS")
        kind.set_conditions_kind("EXISTENTIAL_CONDITIONS")
        kind.set_conditions_kind("UNIVERSAL_CONDITIONS")
        kind.set_conditions_kind("EQUALITIES")
        kind.set_effects_kind("CONDITIONAL_EFFECTS")
        kind.set_effects_kind("FORALL_EFFECTS")
        kind.set_quality_metrics("ACTIONS_COST")
        kind.set_actions_cost_kind("INT_NUMBERS_IN_ACTIONS_COST")
        kind.set_actions_cost_kind("STATIC_FLUENTS_IN_ACTIONS_COST")
        kind.set_quality_metrics("PLAN_LENGTH")
        return kind

    @staticmethod
    def supports(problem_kind: ProblemKind) -> bool:
        return problem_kind <= OcplanEngine.supported_kind()

    @staticmethod
    def satisfies(optimality_guarantee: OptimalityGuarantee) -> bool:
        return optimality_guarantee in (OptimalityGuarantee.SATISFICING,
                                        OptimalityGuarantee.SOLVED_OPTIMALLY)

    @staticmethod
    def supports_plan(plan_kind: PlanKind) -> bool:
        return plan_kind == PlanKind.SEQUENTIAL_PLAN

    # ------------------------------------------------------------------ planning

    def _solve(self, problem: "up.model.AbstractProblem",
               heuristic: Optional[Callable[["up.model.state.State"], Optional[float]]] = None,
               timeout: Optional[float] = None,
               output_stream: Optional[IO[str]] = None) -> PlanGenerationResult:
        from ocplan.api import solve
        from ocplan.errors import OcplanError

        logs: list[LogMessage] = []

        def log(level: LogLevel, message: str) -> None:
            logs.append(LogMessage(level, message))
            if output_stream is not None:
                output_stream.write(f"[{level.name}] {message}\n")

        def result(status, plan=None, metrics=None) -> PlanGenerationResult:
            return PlanGenerationResult(status, plan, self.name, metrics=metrics or {},
                                        log_messages=logs)

        if heuristic is not None:
            log(LogLevel.WARNING, f"{self.name} ignores the heuristic given to solve()")
        if not isinstance(problem, up.model.Problem) or not self.supports(problem.kind):
            # only with the kind check skipped or turned into a warning
            log(LogLevel.ERROR, f"{self.name} does not support this problem's kind: "
                                f"{', '.join(sorted(problem.kind.features))}")
            return result(PlanGenerationResultStatus.UNSUPPORTED_PROBLEM)
        t0 = time.perf_counter()
        try:
            tr = _Translation(problem)
        except up.exceptions.UPException as e:
            log(LogLevel.ERROR, f"PDDLWriter cannot write the problem: {e}")
            return result(PlanGenerationResultStatus.UNSUPPORTED_PROBLEM)
        except OcplanError as e:
            log(LogLevel.ERROR, f"ocplan cannot read the PDDL written for the problem: {e}")
            return result(PlanGenerationResultStatus.UNSUPPORTED_PROBLEM)
        t1 = time.perf_counter()
        for w in (*tr.domain.warnings, *tr.problem.warnings):
            log(LogLevel.WARNING, w)
        optimal = self.optimal or self.optimality_metric_required
        def progress(info: dict) -> None:
            assert output_stream is not None
            output_stream.write("[DEBUG] " + " ".join(f"{k}={v}" for k, v in info.items()) + "\n")
        try:
            res = solve(tr.problem, tr.domain, search=self.search, heuristic=self.heuristic,
                        optimal=optimal, weight=self.weight,
                        time_limit=None if timeout is None else max(0.0, timeout - (t1 - t0)),
                        memory_limit_mb=self.memory_limit_mb,
                        progress=None if output_stream is None else progress,
                        eliminate=self.eliminate)
        except OcplanError as e:  # e.g. a configuration refused for this task
            log(LogLevel.ERROR, str(e))
            return result(PlanGenerationResultStatus.UNSUPPORTED_PROBLEM)
        except MemoryError:
            log(LogLevel.ERROR, "out of memory")
            return result(PlanGenerationResultStatus.MEMOUT)
        metrics = {key: str(value) for key, value in res.statistics.items()}
        metrics["translate_s"] = str(round(t1 - t0, 6))
        metrics["engine_internal_time"] = str(round(time.perf_counter() - t0, 6))
        metrics["configuration"] = " ".join(f"{k}={v}" for k, v in res.config.items())
        if res.plan is not None:
            metrics["cost"] = str(res.plan.cost)
            metrics["plan_length"] = str(len(res.plan))
        log(LogLevel.INFO, f"{res.status.value}; {metrics['configuration']}"
            + (f"; cost {res.plan.cost}, {len(res.plan)} steps" if res.plan is not None else ""))
        status = _status_map()[res.status]
        plan = None
        if res.plan is not None:
            plan = SequentialPlan([tr.action_instance(s.action, s.args) for s in res.plan],
                                  problem.environment)
        return result(status, plan, metrics)

    # ------------------------------------------------------------------ validation

    def _validate(self, problem: "up.model.AbstractProblem",
                  plan: "up.plans.Plan") -> ValidationResult:
        from ocplan.errors import OcplanError
        from ocplan.validate.symbolic import validate_symbolic

        assert isinstance(problem, up.model.Problem) and isinstance(plan, SequentialPlan)
        logs: list[LogMessage] = []
        try:
            tr = _Translation(problem)
        except (up.exceptions.UPException, OcplanError) as e:
            logs.append(LogMessage(LogLevel.ERROR, f"cannot translate the problem: {e}"))
            return ValidationResult(ValidationResultStatus.UNKNOWN, self.name, logs)
        steps = [tr.step(ai) for ai in plan.actions]
        res = validate_symbolic(tr.domain, tr.problem, steps)
        if res.message:
            logs.append(LogMessage(LogLevel.INFO if res.valid else LogLevel.ERROR, res.message))
        metrics = {"steps_checked": str(res.steps_checked), "cost": str(res.cost)}
        if res.valid:
            evaluations = {}
            if len(problem.quality_metrics) == 1:
                cost = int(res.cost) if res.cost == int(res.cost) else res.cost
                evaluations[problem.quality_metrics[0]] = cost
            return ValidationResult(ValidationResultStatus.VALID, self.name, logs,
                                    metric_evaluations=evaluations or None, metrics=metrics)
        if res.failed_step is not None:
            return ValidationResult(ValidationResultStatus.INVALID, self.name, logs,
                                    reason=FailedValidationReason.INAPPLICABLE_ACTION,
                                    inapplicable_action=plan.actions[res.failed_step - 1],
                                    metrics=metrics)
        return ValidationResult(ValidationResultStatus.INVALID, self.name, logs,
                                reason=FailedValidationReason.UNSATISFIED_GOALS, metrics=metrics)


def register(environment: "up.environment.Environment | None" = None) -> None:
    """Add the engine to ``environment``'s factory (the global one by default)
    as ``"ocplan"``; a second call does nothing."""
    env = up.environment.get_environment() if environment is None else environment
    if ENGINE_NAME not in env.factory.engines:
        env.factory.add_engine(ENGINE_NAME, __name__, "OcplanEngine")


register()
