"""PDDL syntax: text <-> immutable AST (``ocplan.pddl.ast``)."""
from ocplan.pddl.parser import (
    parse_domain,
    parse_domain_file,
    parse_problem,
    parse_problem_file,
    read_domain_name,
)

__all__ = ["parse_domain", "parse_domain_file", "parse_problem", "parse_problem_file",
           "read_domain_name"]
