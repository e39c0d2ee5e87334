"""Plan post-processing: greedy action elimination (Nakhost and Müller, 2010).

Greedy searches often return plans with detours: a block put down and picked
up again, a pick followed by a place back where it was.  Action elimination
tries to drop each step; the steps that the removal makes inapplicable are
dropped too; if the rest still reaches the goal, the shorter plan is kept.
The result is never longer or costlier than the input and is always valid
(every kept step is checked against the state it is applied in).
"""
from __future__ import annotations

from ocplan.search.result import Plan, PlanStep
from ocplan.task.strips import GroundTask


def _operator_ids(task: GroundTask, plan: Plan) -> list[int] | None:
    index = {(op.name, op.args): i for i, op in enumerate(task.operators)}
    ids = [index.get((s.action, s.args)) for s in plan.steps]
    return None if None in ids else ids  # type: ignore[return-value]


def _try_without(task: GroundTask, ops: list[int], skip: int) -> list[int] | None:
    """The plan without ``ops[skip]`` and the steps that become inapplicable,
    or None when that plan no longer reaches the goal."""
    pre, neg, add, dele = task.pre_mask, task.neg_mask, task.add_mask, task.del_mask
    state = task.init
    kept = []
    for i, o in enumerate(ops):
        if i == skip:
            continue
        pm = pre[o]
        if (state & pm) != pm or (state & neg[o]):
            continue
        state = (state & ~dele[o]) | add[o]
        kept.append(o)
    return kept if task.is_goal(state) else None


def eliminate_actions(task: GroundTask, plan: Plan) -> Plan:
    """Greedy action elimination until no single removal helps."""
    ops = _operator_ids(task, plan)
    if ops is None:
        return plan
    cost = task.cost
    improved = True
    while improved:
        improved = False
        i = 0
        while i < len(ops):
            shorter = _try_without(task, ops, i)
            if shorter is not None and sum(cost[o] for o in shorter) <= sum(cost[o] for o in ops):
                ops = shorter
                improved = True
            else:
                i += 1
    steps = tuple(PlanStep(task.operators[o].name, task.operators[o].args) for o in ops)
    return Plan(steps, sum(cost[o] for o in ops))
