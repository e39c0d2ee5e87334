"""A reference hFF variant that no search selects, for the tests: "counters",
a unit-cost relaxed plan from layers found with precondition counters (hmax
best supporters), checked for validity and against the production variants
(``ocplan.search.heuristics.hff``) on dead ends and goal states."""
from __future__ import annotations

from ocplan.search.heuristics.base import INF
from ocplan.search.heuristics.relaxed_task import RelaxedTask, applicable_in, extract_plan
from ocplan.task.strips import GroundTask

class CountersHFF:
    """``function``, ``plan_function`` and ``preferred_function`` as
    ``HFFHeuristic``'s, for a STRIPS unit-cost task."""

    def __init__(self, task: GroundTask) -> None:
        rt = RelaxedTask(task)
        plan_fn = self.plan_function = counters_plan_function(rt)
        self.function = lambda s: plan_fn(s)[0]

        def preferred(s):
            h, plan = plan_fn(s)
            return h, applicable_in(plan, s, rt.pre_mask)

        self.preferred_function = preferred

    def __call__(self, state: int) -> float:
        return self.function(state)


def counters_plan_function(rt: RelaxedTask):
    """hFF for unit costs with hmax (layered) best supporters, found with
    precondition counters layer by layer: ``state -> (h, plan)``."""
    goals, n_goals = rt.goals, len(rt.goals)
    supporter = [-1] * rt.n_facts

    def hff_unit_plan(state, decode=rt.decode, reached0=[False] * rt.n_facts,
                      pre_count=rt.pre_count, pre_of=rt.pre_of, pre=rt.pre,
                      adds=rt.adds, costs=rt.costs, no_pre=rt.no_pre,
                      is_goal=rt.is_goal, goals=goals, n_goals=n_goals, sup=supporter):
        layer = decode(state)
        reached = reached0[:]
        todo = n_goals
        for f in layer:
            reached[f] = True
            sup[f] = -1
            todo -= is_goal[f]
        if todo <= 0:
            return 0, ()
        left = pre_count[:]
        ready = list(no_pre)
        while True:
            for f in layer:
                for o in pre_of[f]:
                    n = left[o] - 1
                    left[o] = n
                    if not n:
                        ready.append(o)
            if not ready:
                return INF, ()
            layer = []
            for o in ready:
                for a in adds[o]:
                    if not reached[a]:
                        reached[a] = True
                        sup[a] = o
                        layer.append(a)
                        todo -= is_goal[a]
            if todo <= 0:
                break
            ready = []
        return extract_plan(goals, sup, pre, costs)

    return hff_unit_plan
