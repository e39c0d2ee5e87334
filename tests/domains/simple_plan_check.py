"""A tiny, independent STRIPS plan checker for the shipped domains' tests.

It shares no code with ocplan (neither the parser nor instantiation): it reads
the PDDL with its own s-expression reader, substitutes each plan step's
arguments into the schema, checks parameter types, positive and negative
preconditions, applies deletes then adds, and finally checks the goal.  It
supports exactly what the shipped pick/place domains use.
"""
from __future__ import annotations

import re
from pathlib import Path


def _tokens(text: str) -> list[str]:
    text = re.sub(r";[^\n]*", " ", text.lower())
    return re.findall(r"\(|\)|[^\s()]+", text)


def _read(tokens: list[str], i: int = 0):
    if tokens[i] == "(":
        out, i = [], i + 1
        while tokens[i] != ")":
            item, i = _read(tokens, i)
            out.append(item)
        return out, i + 1
    return tokens[i], i + 1


def sexpr(path: Path):
    tree, _ = _read(_tokens(Path(path).read_text()))
    return tree


def _typed_list(items: list[str]) -> list[tuple[str, str]]:
    out, pending, i = [], [], 0
    while i < len(items):
        if items[i] == "-":
            out += [(name, items[i + 1]) for name in pending]
            pending, i = [], i + 2
        else:
            pending.append(items[i])
            i += 1
    return out + [(name, "object") for name in pending]


def _section(tree, key):
    for part in tree[2:]:
        if isinstance(part, list) and part and part[0] == key:
            return part[1:]
    return []


def _literals(cond) -> list[tuple[bool, tuple[str, ...]]]:
    if not cond:
        return []
    if cond[0] == "and":
        return [lit for part in cond[1:] for lit in _literals(part)]
    if cond[0] == "not":
        return [(False, tuple(cond[1]))]
    return [(True, tuple(cond))]


class Checker:
    def __init__(self, domain_file: Path, problem_file: Path):
        dom, prob = sexpr(domain_file), sexpr(problem_file)
        self.parents: dict[str, str] = {}
        for name, parent in _typed_list(_section(dom, ":types")):
            self.parents[name] = parent
        self.types = dict(_typed_list(_section(dom, ":constants")))
        self.types.update(_typed_list(_section(prob, ":objects")))
        self.actions = {}
        for part in dom[2:]:
            if part[0] == ":action":
                fields = dict(zip(part[2::2], part[3::2]))
                self.actions[part[1]] = (
                    _typed_list(fields[":parameters"]),
                    _literals(fields.get(":precondition", [])),
                    _literals(fields[":effect"]),
                )
        self.init = {tuple(atom) for atom in _section(prob, ":init")}
        self.goal = _literals(_section(prob, ":goal")[0])

    def _is_a(self, obj_type: str, wanted: str) -> bool:
        while True:
            if obj_type == wanted or wanted == "object":
                return True
            if obj_type not in self.parents:
                return False
            obj_type = self.parents[obj_type]

    def run(self, steps: list[tuple[str, ...]]) -> tuple[bool, str, set]:
        """(valid, message, final state) for a list of (action, arg, ...) steps."""
        state = set(self.init)
        for index, (name, *args) in enumerate(steps, 1):
            if name not in self.actions:
                return False, f"step {index}: unknown action {name}", state
            params, pre, eff = self.actions[name]
            if len(args) != len(params):
                return False, f"step {index}: wrong arity", state
            binding = {}
            for (var, wanted), arg in zip(params, args):
                if arg not in self.types or not self._is_a(self.types[arg], wanted):
                    return False, f"step {index}: {arg} is not a {wanted}", state
                binding[var] = arg
            ground = lambda atom: tuple(binding.get(t, t) for t in atom)  # noqa: E731
            for positive, atom in pre:
                if (ground(atom) in state) != positive:
                    return False, f"step {index} {name} {' '.join(args)}: precondition {positive} {ground(atom)} fails", state
            state -= {ground(a) for pos, a in eff if not pos}
            state |= {ground(a) for pos, a in eff if pos}
        for positive, atom in self.goal:
            if (atom in state) != positive:
                return False, f"goal {atom} not reached", state
        return True, "valid", state


def read_plan(path: Path) -> list[tuple[str, ...]]:
    steps = []
    for line in Path(path).read_text().lower().splitlines():
        line = line.split(";", 1)[0].strip()
        if line:
            steps.append(tuple(line.strip("()").split()))
    return steps
