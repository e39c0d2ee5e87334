"""Instantiation: from a parsed domain and problem to a ground STRIPS task.

Note on words: tools such as pyperplan call this step "grounding"; in ocplan
"grounding" means *symbol* grounding (``ocplan.grounding``).  Producing ground
operators from action schemas is *instantiation*.
"""
from ocplan.task.strips import GroundAtom, GroundTask, Operator, State

__all__ = ["GroundAtom", "GroundTask", "Operator", "State"]
