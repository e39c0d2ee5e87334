"""ocplan: object-centered manipulation planning (Agostini and Lee).

A pure-Python PDDL toolkit with its own search engine, the paper's pick/place
domains, plan validation (symbolic and PyBullet physics) and GMM symbol grounding.
"""
__version__ = "0.1.0"
