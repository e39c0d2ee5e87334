"""The delete-relaxation heuristics hmax and hadd; hFF is in
``ocplan.search.heuristics.hff`` (imported here too).

The pieces, each in its own module: the relaxed task and relaxed plans
(``relaxed_task``), the Dijkstra-style exploration (``dijkstra``), the
bitmask layers of unit-cost tasks (``layers``).  ADL tasks (conditional
effects, axioms) are relaxed through their STRIPS view (``base.relaxed_view``).
"""
from __future__ import annotations

from ocplan.search.heuristics.base import Heuristic, preferred_in_task, relaxed_view
from ocplan.search.heuristics.dijkstra import (hadd_and_plan, hadd_value, heap_max_exploration,
                                               hmax_value, sum_exploration)
from ocplan.search.heuristics.hff import HFFHeuristic
from ocplan.search.heuristics.layers import hmax_layers_function
from ocplan.search.heuristics.relaxed_task import RelaxedTask, applicable_in
from ocplan.task.strips import GroundTask

__all__ = ["HAddHeuristic", "HFFHeuristic", "HMaxHeuristic"]


class HMaxHeuristic(Heuristic):
    """hmax: bitmask layers for unit costs, else Dijkstra on a heap."""

    name = "hmax"
    admissible = True
    consistent = True

    def __init__(self, task: GroundTask) -> None:
        super().__init__(task)
        task, _ = relaxed_view(task)
        rt = RelaxedTask(task)
        if rt.unit_cost:
            self.function = hmax_layers_function(task, rt)
        else:
            self.function = heap_max_exploration(rt, hmax_value)


class HAddHeuristic(Heuristic):
    """hadd; its preferred operators (as Fast Downward's add()) are those of the
    relaxed plan of hadd best supporters whose positive preconditions hold."""

    name = "hadd"
    preferred_operators = True

    def __init__(self, task: GroundTask) -> None:
        super().__init__(task)
        task, owner = relaxed_view(task)
        rt = RelaxedTask(task)
        self.function = sum_exploration(rt, hadd_value, supporters=False)
        both = sum_exploration(rt, hadd_and_plan)

        def hadd_preferred(state, both=both, pre_mask=rt.pre_mask):
            h, plan = both(state)
            return h, applicable_in(plan, state, pre_mask)

        self.preferred_function = preferred_in_task(hadd_preferred, owner)
