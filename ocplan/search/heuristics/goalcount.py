"""Goal count: the number of goal literals (positive and negative) not yet true."""
from __future__ import annotations

from ocplan.search.heuristics.base import Heuristic
from ocplan.task.strips import GroundTask


class GoalCountHeuristic(Heuristic):
    name = "goalcount"
    admissible = False  # one operator may achieve several goals at cost 1

    def __init__(self, task: GroundTask) -> None:
        super().__init__(task)
        gm, gn = task.goal_mask, task.goal_neg_mask

        def goalcount(state: int, gm=gm, gn=gn) -> int:
            return (gm & ~state).bit_count() + (state & gn).bit_count()

        self.function = goalcount
