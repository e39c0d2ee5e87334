"""What a search returns: a status, a lifted plan, and statistics."""
from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Any


class Status(enum.Enum):
    SOLVED = "solved"                        # a plan, optimality not proven
    SOLVED_OPTIMALLY = "solved-optimally"    # a plan proven optimal
    UNSOLVABLE = "unsolvable"                # proven: the reachable space holds no goal
    UNSOLVED_INCOMPLETE = "unsolved"         # gave up without proof (e.g. dead ends pruned)
    TIMEOUT = "timeout"
    MEMOUT = "memout"


@dataclass(frozen=True, slots=True)
class PlanStep:
    action: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        return "(" + " ".join((self.action, *self.args)) + ")"


@dataclass(frozen=True, slots=True)
class Plan:
    steps: tuple[PlanStep, ...]
    cost: int

    def __len__(self) -> int:
        return len(self.steps)

    def __iter__(self):
        return iter(self.steps)


@dataclass(slots=True)
class SearchStats:
    expanded: int = 0
    generated: int = 0
    evaluated: int = 0
    reopened: int = 0
    search_seconds: float = 0.0
    extra: dict[str, Any] = field(default_factory=dict)


@dataclass(slots=True)
class SearchResult:
    status: Status
    plan: Plan | None
    stats: SearchStats
    config: dict[str, Any] = field(default_factory=dict)

    def __bool__(self) -> bool:
        return self.plan is not None

    @property
    def solved(self) -> bool:
        return self.status in (Status.SOLVED, Status.SOLVED_OPTIMALLY)
