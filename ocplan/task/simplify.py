"""Task simplifications that keep every plan's validity and cost.

``relevance(task)`` is a backward relevance analysis.  A fact is relevant
positively (R) when the goal or a relevant operator needs it true, and
negatively (N) when the goal or a relevant operator needs it false.  An
operator is relevant when it adds a fact of R or deletes a fact of N.  Dropping
an irrelevant operator from a plan can only leave R facts truer and N facts
falser, so the rest of the plan stays valid and no more costly.  Facts outside
R and N are then removed, and ids are renumbered densely in their old order.
"""
from __future__ import annotations

from ocplan.task.strips import GroundTask, Operator, bits


def relevance(task: GroundTask) -> GroundTask:
    """A new task without the operators and facts that cannot matter."""
    ops = task.operators
    adders: dict[int, list[int]] = {}
    deleters: dict[int, list[int]] = {}
    for i, o in enumerate(ops):
        for f in o.add:
            adders.setdefault(f, []).append(i)
        for f in o.delete:
            deleters.setdefault(f, []).append(i)

    need_true: set[int] = set()
    need_false: set[int] = set()
    relevant_ops: set[int] = set()
    todo: list[tuple[bool, int]] = [(True, f) for f in task.goal] + [(False, f) for f in task.goal_neg]
    while todo:
        positive, f = todo.pop()
        if positive:
            if f in need_true:
                continue
            need_true.add(f)
            supporters = adders.get(f, ())
        else:
            if f in need_false:
                continue
            need_false.add(f)
            supporters = deleters.get(f, ())
        for i in supporters:
            if i in relevant_ops:
                continue
            relevant_ops.add(i)
            todo.extend((True, g) for g in ops[i].pre)
            todo.extend((False, g) for g in ops[i].pre_neg)

    kept_facts = sorted(need_true | need_false)
    new_id = {old: new for new, old in enumerate(kept_facts)}

    def renumber(ids) -> tuple[int, ...]:
        return tuple(new_id[f] for f in ids if f in new_id)

    operators = []
    for i in sorted(relevant_ops):
        o = ops[i]
        operators.append(Operator(o.name, o.args, renumber(o.pre), renumber(o.pre_neg),
                                  renumber(o.add), renumber(o.delete), o.cost))
    init = 0
    for f in bits(task.init):
        if f in new_id:
            init |= 1 << new_id[f]
    return GroundTask(
        facts=tuple(task.facts[f] for f in kept_facts),
        operators=tuple(operators),
        init=init,
        goal=renumber(task.goal),
        goal_neg=renumber(task.goal_neg),
        unit_cost=all(o.cost == 1 for o in operators),
        name=task.name,
    )


def restrict_to_reachable(facts: tuple, operators: list[Operator], init: set[int],
                          goal: set[int]) -> tuple[tuple, list[Operator], dict[int, int] | None]:
    """Relaxed reachability again, on ground operators, after pruning removed
    some: operators whose preconditions became unreachable go, and so do
    the facts no longer reachable (except goal facts, which must stay visible).

    Returns (facts, operators, old id -> new id), the mapping None when no
    fact was removed.  New ids keep the old order, so sorted stays sorted."""
    waiting = [len(o.pre) for o in operators]
    users: dict[int, list[int]] = {}
    for i, o in enumerate(operators):
        for f in o.pre:
            users.setdefault(f, []).append(i)
    reached = set(init)
    todo = list(init)
    usable = [i for i, n in enumerate(waiting) if n == 0]
    while todo or usable:
        for i in usable:
            for f in operators[i].add:
                if f not in reached:
                    reached.add(f)
                    todo.append(f)
        usable = []
        while todo:
            f = todo.pop()
            for i in users.get(f, ()):
                waiting[i] -= 1
                if waiting[i] == 0:
                    usable.append(i)
    kept_ops = [o for i, o in enumerate(operators) if waiting[i] == 0]
    keep = reached | goal
    if len(keep) == len(facts):
        return facts, kept_ops, None
    new_id = {old: new for new, old in enumerate(sorted(keep))}
    out = []
    for o in kept_ops:
        # pre and add are reachable; deletes and negative preconditions of
        # facts that never become true change nothing
        delete = tuple(new_id[f] for f in o.delete if f in reached)
        add = tuple(new_id[f] for f in o.add)
        if add or delete:
            out.append(Operator(o.name, o.args, tuple(new_id[f] for f in o.pre),
                                tuple(new_id[f] for f in o.pre_neg if f in reached), add, delete,
                                o.cost))
    return tuple(facts[f] for f in sorted(keep)), out, new_id
