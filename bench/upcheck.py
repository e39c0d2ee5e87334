#!/usr/bin/env python3
"""Check a plan with unified-planning's PlanValidator (independent of ocplan).

    python bench/upcheck.py DOMAIN PROBLEM PLAN [PLAN ...]

Reads DOMAIN and PROBLEM with ``unified_planning.io.PDDLReader`` (once: the
reader is the slow part, seconds on larger tasks) and each PLAN as
IPC plan lines (``(action arg ...)``, ``;`` comments and a ``; cost = N``
line ignored; ``N: (action ...)`` prefixes accepted), then validates it with
the sequential plan validator.  Prints one JSON line per plan, in order,
``{"plan": ..., "verdict": ..., "message": ..., "cost": ...}`` with verdict
valid, invalid, n/a (unified-planning cannot read the task, e.g. derived
predicates) or error (unreadable plan, unknown action or object); exits 1 if a
plan is invalid, else 2 if one had an error, else 3 if n/a, else 0.

Needs unified-planning in the Python that runs it (``OCPLAN_VENV``); the
benchmark runs it as a subprocess, so the runner itself stays standard
library only.
"""
from __future__ import annotations

import functools
import json
import re
import sys


def _out(verdict: str, message: str = "", cost=None, code: int = 0, plan: str = "") -> int:
    print(json.dumps({"plan": plan, "verdict": verdict, "message": message[:400], "cost": cost}),
          flush=True)
    return code


def plan_steps(text: str) -> list[tuple[str, list[str]]]:
    steps = []
    for raw in text.splitlines():
        line = raw.split(";", 1)[0].strip()
        if not line:
            continue
        line = re.sub(r"^\d+(\.\d+)?\s*:\s*", "", line)       # "0: (a b)" prefixes
        line = re.sub(r"\s*\[[^\]]*\]\s*$", "", line)          # "[duration]" suffixes
        m = re.fullmatch(r"\(\s*([^()\s]+)((?:\s+[^()\s]+)*)\s*\)", line)
        if not m:
            raise ValueError(f"unreadable plan line: {raw.strip()!r}")
        steps.append((m.group(1).lower(), m.group(2).lower().split()))
    return steps


def main(argv: list[str]) -> int:
    if len(argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    domain, problem, plans = argv[0], argv[1], argv[2:]
    dom_text = open(domain, encoding="utf-8", errors="replace").read()
    if re.search(r"\(\s*:derived\b", dom_text, re.IGNORECASE):
        for plan in plans:
            _out("n/a", "unified-planning does not read derived predicates", plan=plan)
        return 3
    try:
        import unified_planning.shortcuts as up
        from unified_planning.io import PDDLReader
        up.get_environment().credits_stream = None
        task = PDDLReader().parse_problem(domain, problem)
    except Exception as e:  # noqa: BLE001 - any reader failure means "cannot judge"
        for plan in plans:
            _out("n/a", f"PDDLReader: {type(e).__name__}: {e}", plan=plan)
        return 3
    codes = {check(task, plan) for plan in plans}
    return next((c for c in (1, 2, 3) if c in codes), 0)


def check(task, plan: str) -> int:
    """Validate one plan file against the parsed task; prints its JSON line."""
    from unified_planning.engines.plan_validator import SequentialPlanValidator
    from unified_planning.plans import ActionInstance, SequentialPlan

    out = functools.partial(_out, plan=plan)
    try:
        steps = plan_steps(open(plan, encoding="utf-8").read())
        actions = {a.name.lower(): a for a in task.actions}
        objects = {o.name.lower(): o for o in task.all_objects}
        instances = []
        for name, args in steps:
            if name not in actions:
                raise ValueError(f"unknown action {name!r}")
            missing = [a for a in args if a not in objects]
            if missing:
                raise ValueError(f"unknown object(s) {missing} in ({name} {' '.join(args)})")
            instances.append(ActionInstance(actions[name], [objects[a] for a in args]))
    except (OSError, ValueError) as e:
        return out("error", str(e), code=2)
    try:
        validator = SequentialPlanValidator(environment=task.environment)
        result = validator.validate(task, SequentialPlan(instances))
    except Exception as e:  # noqa: BLE001 - an unsupported kind is "cannot judge"
        return out("n/a", f"PlanValidator: {type(e).__name__}: {e}", code=3)
    cost = None
    for value in (result.metric_evaluations or {}).values():
        try:
            cost = float(value.constant_value()) if hasattr(value, "constant_value") \
                else float(value)
        except (TypeError, ValueError):
            cost = str(value)
    if isinstance(cost, float) and cost.is_integer():
        cost = int(cost)
    valid = result.status.name == "VALID"
    reason = str(result.reason.name) if getattr(result, "reason", None) else ""
    msg = (getattr(result, "inapplicable_action", None) and
           f"inapplicable action {result.inapplicable_action}") or reason
    for log in result.log_messages or []:
        msg = (msg + "; " if msg else "") + str(log.message)
    return out("valid" if valid else "invalid", msg, cost, 0 if valid else 1)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
