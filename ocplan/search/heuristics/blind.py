"""The blind heuristic: 0 in goal states, else the cheapest operator cost."""
from __future__ import annotations

from ocplan.search.heuristics.base import Heuristic
from ocplan.task.strips import GroundTask


class BlindHeuristic(Heuristic):
    name = "blind"
    admissible = True
    consistent = True

    def __init__(self, task: GroundTask) -> None:
        super().__init__(task)
        # Any non-goal state needs at least one more operator.
        self.min_cost = min(task.cost) if task.cost else 0
        gm, gn, c = task.goal_mask, task.goal_neg_mask, self.min_cost

        def blind(state: int, gm=gm, gn=gn, c=c) -> int:
            if (state & gm) == gm and not (state & gn):
                return 0
            return c

        self.function = blind
