"""Plan validation: the symbolic check (VAL semantics, ``symbolic.py``) and the
PyBullet physics replay (``physics.py``).

>>> from ocplan.validate import validate_plan
>>> report = validate_plan("domains/oc/domain.pddl", "domains/oc/paper-16.pddl",
...                        "domains/oc/paper-16.plan", physics=True)   # doctest: +SKIP
>>> report.valid, report.symbolic.cost, report.physics.max_displacement_m  # doctest: +SKIP

Importing this package imports neither numpy nor pybullet; the replay does,
when it runs.
"""
from __future__ import annotations

from typing import Any

from ocplan.validate.result import (
    CheckOutcome, PhysicsResult, Reason, StepPhysics, SymbolicResult, ValidationReport,
)
from ocplan.validate.symbolic import SymbolicValidator, validate_symbolic
from ocplan.validate.validator import validate_plan

__all__ = [
    "validate_plan", "validate_solution", "validate_symbolic", "SymbolicValidator",
    "ValidationReport", "SymbolicResult", "PhysicsResult", "StepPhysics", "CheckOutcome", "Reason",
]


def validate_solution(result: Any, *, physics: bool = False, domain: Any = None, problem: Any = None,
                      **options: Any) -> ValidationReport:
    """Validate the plan of an ``ocplan.api.solve`` result with the same code as
    ``ocplan validate`` (``ocplan solve --validate [--physics]``).

    The domain and problem are re-read from ``result.domain_file`` and
    ``result.problem_file`` unless given (as ASTs or paths)."""
    if result.plan is None:
        raise ValueError("the result has no plan to validate")
    dom = domain if domain is not None else result.domain_file
    prob = problem if problem is not None else result.problem_file
    if dom is None or prob is None:
        from ocplan.errors import InputError

        raise InputError("validate_solution needs the domain and problem (files or ASTs)")
    return validate_plan(dom, prob, list(result.plan.steps), physics=physics,
                         domain_file=result.domain_file, problem_file=result.problem_file, **options)
