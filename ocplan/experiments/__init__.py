"""The paper's experiments that run the planner (``ocplan experiment ...``)."""
