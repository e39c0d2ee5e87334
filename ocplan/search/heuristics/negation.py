"""Negative conditions made positive for the delete relaxation.

The plain relaxation drops negative preconditions and negative goals, so an
operator needing ``not p`` is free in it however hard making ``p`` false is
(tidybot: a base may move onto a cell another object occupies).  Fast
Downward's translator keeps them: ``not p`` becomes a value of ``p``'s
variable, reached by the operators deleting ``p``.  ``negation_view`` does the
same on a STRIPS task: each fact ``f`` that occurs negated (in a
precondition or the goal) gets a complement fact, id ``n + f`` (``n`` the
task's fact count; the ids ``n + f`` of the other facts are never reached),
true exactly where ``f`` is false:

* ``not f`` in a precondition or goal becomes the complement, positive;
* an operator deleting ``f`` adds its complement, one adding ``f`` deletes it.

The view is the same task written differently (its reachable states are the
task's, each with its complements), so every relaxation of it is still a
relaxation of the task: hmax stays admissible and h = inf stays a true dead
end.  A state of the task becomes a view state with ``lift``: one shift, one
mask, no loop.  Operator ids are the task's, so preferred operators need no
mapping.

Tasks without negative conditions, and ADL tasks (their relaxed view keeps
conditional effects apart; not compiled here), get the task itself.
"""
from __future__ import annotations

from ocplan.task.strips import GroundTask, Operator, mask


def negated_facts(task: GroundTask) -> list[int]:
    """The facts occurring negated in a precondition or the goal, ascending."""
    seen = set(task.goal_neg)
    for op in task.operators:
        seen.update(op.pre_neg)
    return sorted(seen)


def negation_view(task: GroundTask):
    """``(view, lift)``: the task with complement facts (see the module) and
    ``lift(state) -> view state``; ``(task, None)`` when nothing is negated or
    the task is ADL.  Made once per task."""
    cached = task.__dict__.get("_negation_view")
    if cached is not None:
        return cached
    neg = negated_facts(task)
    if not neg or task.is_adl:
        result = (task, None)
    else:
        n = task.n_facts
        negset = set(neg)
        facts = list(task.facts) + [("not",) + tuple(task.facts[f]) if f in negset
                                    else ("ocplan:unused", str(f)) for f in range(n)]
        # Operators list ascending fact ids (instantiation sorts them) and the
        # complements' ids are above every fact's: appending keeps them ascending.
        ops = []
        for op in task.operators:
            pre_neg, add, delete = op.pre_neg, op.add, op.delete
            ops.append(Operator(
                op.name, op.args, op.pre + tuple([n + f for f in pre_neg]) if pre_neg else op.pre,
                (), add + tuple([n + f for f in delete if f in negset]),
                delete + tuple([n + f for f in add if f in negset]), op.cost, op.effects))
        negmask = mask(neg)

        def lift(state, negmask=negmask, n=n):
            return state | ((negmask & ~state) << n)

        goal = tuple(sorted({*task.goal, *(n + f for f in task.goal_neg)}))
        view = GroundTask(tuple(facts), tuple(ops), lift(task.init), goal, (),
                          unit_cost=task.unit_cost, name=task.name)
        result = (view, lift)
    task.__dict__["_negation_view"] = result
    return result


def lifted(function, lift):
    """``function`` of view states as a function of task states."""
    if lift is None:
        return function

    def on_task_state(state, function=function, lift=lift):
        return function(lift(state))

    return on_task_state
