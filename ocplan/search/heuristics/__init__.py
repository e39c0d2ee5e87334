"""Heuristics: blind, goalcount, hmax, hadd, hff (preferred operators), lmcut;
goalbound and lmcount in their own modules (ocplan.search.registry lists all)."""
from ocplan.search.heuristics.base import INF, Heuristic
from ocplan.search.heuristics.blind import BlindHeuristic
from ocplan.search.heuristics.goalcount import GoalCountHeuristic
from ocplan.search.heuristics.lmcut import LMCutHeuristic
from ocplan.search.heuristics.hff import HFFHeuristic
from ocplan.search.heuristics.relaxation import HAddHeuristic, HMaxHeuristic

__all__ = [
    "INF", "Heuristic", "BlindHeuristic", "GoalCountHeuristic", "HMaxHeuristic",
    "HAddHeuristic", "HFFHeuristic", "LMCutHeuristic",
]
