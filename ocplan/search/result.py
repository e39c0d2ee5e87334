"""What a search returns: a status, a lifted plan, and statistics."""
from __future__ import annotations

import enum
TYPE_CHECKING = False
if TYPE_CHECKING:  # typing costs 4.5 ms at start-up; annotations only need it for checkers
    from typing import Any

from ocplan.records import MutableRecord, Record


class Status(enum.Enum):
    SOLVED = "solved"                        # a plan, optimality not proven
    SOLVED_OPTIMALLY = "solved-optimally"    # a plan proven optimal
    UNSOLVABLE = "unsolvable"                # proven: the reachable space holds no goal
    UNSOLVED_INCOMPLETE = "unsolved"         # gave up without proof (e.g. dead ends pruned)
    TIMEOUT = "timeout"
    MEMOUT = "memout"
    # Internal: a state cap (Budget.max_states) ended the search.  The policies
    # (ocplan.search.policy) start their next phase on it and solve_task reports
    # it as MEMOUT, so no user sees it (the CLI has no exit code for it).
    STATE_LIMIT = "state-limit"


class PlanStep(Record):
    action: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        return "(" + " ".join((self.action, *self.args)) + ")"


class Plan(Record):
    steps: tuple[PlanStep, ...]
    cost: int

    def __len__(self) -> int:
        return len(self.steps)

    def __iter__(self):
        return iter(self.steps)


class SearchStats(MutableRecord):
    """Counters of one search; ``extra`` holds search-specific figures."""

    __slots__ = ("expanded", "generated", "evaluated", "reopened", "search_seconds", "extra")

    def __init__(self, expanded: int = 0, generated: int = 0, evaluated: int = 0,
                 reopened: int = 0, search_seconds: float = 0.0,
                 extra: dict[str, Any] | None = None) -> None:
        self.expanded = expanded
        self.generated = generated
        self.evaluated = evaluated
        self.reopened = reopened
        self.search_seconds = search_seconds
        self.extra = {} if extra is None else extra


class SearchResult(MutableRecord):
    __slots__ = ("status", "plan", "stats", "config")

    def __init__(self, status: Status, plan: Plan | None, stats: SearchStats,
                 config: dict[str, Any] | None = None) -> None:
        self.status = status
        self.plan = plan
        self.stats = stats
        self.config = {} if config is None else config

    def __bool__(self) -> bool:
        return self.plan is not None

    @property
    def solved(self) -> bool:
        return self.status in (Status.SOLVED, Status.SOLVED_OPTIMALLY)
