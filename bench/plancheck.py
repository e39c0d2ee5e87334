"""A small, independent STRIPS plan checker for the benchmark harness.

It shares no code with ocplan (nor with pyperplan or Fast Downward), so that a
bug in a planner's parser or instantiation cannot hide behind it.  It covers
what the benchmark domains use: :strips, :typing (hierarchies, ``either``),
:constants, :negative-preconditions, :equality and constant :action-costs.
Anything else (``or``, ``forall``, ``when``, ...) raises ``Unsupported``.

Usage as a script::

    python bench/plancheck.py DOMAIN PROBLEM PLAN     # exit 0 valid, 1 invalid, 2 error
"""
from __future__ import annotations

import re
import sys
from dataclasses import dataclass, field
from pathlib import Path


class CheckError(Exception):
    """The input could not be read (syntax, unknown name)."""


class Unsupported(CheckError):
    """The domain uses a feature this checker does not implement."""


# --------------------------------------------------------------------------- s-expressions

_TOKEN = re.compile(r"[()]|\?[^\s()?]*|[^\s()?]+")

def parse_sexpr(text: str):
    """Parse PDDL text into nested lists of lower-case strings (';' comments dropped)."""
    tokens: list[str] = []
    for line in text.splitlines():
        line = line.split(";", 1)[0].lower()
        # '?' always starts a variable: IPC files have '(aircraft?a)' (zenotravel)
        tokens.extend(_TOKEN.findall(line))
    stack: list[list] = [[]]
    for tok in tokens:
        if tok == "(":
            stack.append([])
        elif tok == ")":
            if len(stack) == 1:
                raise CheckError("unbalanced ')'")
            done = stack.pop()
            stack[-1].append(done)
        else:
            stack[-1].append(tok)
    if len(stack) != 1:
        raise CheckError("unbalanced '('")
    return stack[0]


def typed_list(items: list) -> list[tuple[str, tuple[str, ...]]]:
    """``a b - t c`` -> [(a, (t,)), (b, (t,)), (c, (object,))]; ``- (either x y)`` too."""
    out: list[tuple[str, tuple[str, ...]]] = []
    pending: list[str] = []
    i = 0
    while i < len(items):
        item = items[i]
        if item == "-":
            if i + 1 >= len(items):
                raise CheckError("'-' without a type")
            t = items[i + 1]
            types = tuple(t[1:]) if isinstance(t, list) and t and t[0] == "either" else (t,)
            out.extend((name, types) for name in pending)
            pending = []
            i += 2
            continue
        if isinstance(item, list):
            raise CheckError(f"unexpected list in typed list: {item}")
        pending.append(item)
        i += 1
    out.extend((name, ("object",)) for name in pending)
    return out


# --------------------------------------------------------------------------- domain and problem

@dataclass
class Action:
    name: str
    params: list[tuple[str, tuple[str, ...]]]
    pre: list[tuple[bool, tuple[str, ...]]]      # (positive?, (pred, args...)); pred may be '='
    add: list[tuple[str, ...]]
    delete: list[tuple[str, ...]]
    cost: int


@dataclass
class Domain:
    name: str
    supertypes: dict[str, set[str]] = field(default_factory=dict)  # type -> itself and ancestors
    constants: dict[str, tuple[str, ...]] = field(default_factory=dict)
    actions: dict[str, Action] = field(default_factory=dict)


def _literals(cond, where: str) -> list[tuple[bool, tuple[str, ...]]]:
    if cond == [] or cond is None:
        return []
    if not isinstance(cond, list) or not cond:
        raise CheckError(f"{where}: bad condition {cond!r}")
    head = cond[0]
    if head == "and":
        out = []
        for part in cond[1:]:
            out.extend(_literals(part, where))
        return out
    if head == "not":
        inner = _literals(cond[1], where)
        if len(inner) != 1 or not inner[0][0]:
            raise Unsupported(f"{where}: 'not' over a non-atom")
        return [(False, inner[0][1])]
    if head in ("or", "imply", "exists", "forall", "when"):
        raise Unsupported(f"{where}: '{head}' is not supported by plancheck")
    if any(isinstance(x, list) for x in cond):
        raise CheckError(f"{where}: nested term in atom {cond!r}")
    return [(True, tuple(cond))]


def _effects(eff, where: str) -> tuple[list, list, int]:
    add, delete, cost = [], [], 0
    parts = eff[1:] if isinstance(eff, list) and eff and eff[0] == "and" else [eff]
    for part in parts:
        if not part:
            continue
        head = part[0]
        if head == "increase":
            if part[1] != ["total-cost"]:
                raise Unsupported(f"{where}: increase of {part[1]!r}")
            try:
                cost += int(part[2])
            except (ValueError, TypeError):
                raise Unsupported(f"{where}: non-constant cost {part[2]!r}") from None
        elif head == "not":
            delete.append(tuple(part[1]))
        elif head in ("forall", "when", "assign", "decrease", "scale-up", "scale-down"):
            raise Unsupported(f"{where}: '{head}' effects are not supported by plancheck")
        else:
            add.append(tuple(part))
    return add, delete, cost


def parse_domain(text: str) -> Domain:
    top = parse_sexpr(text)
    if len(top) != 1 or top[0][:1] != ["define"]:
        raise CheckError("domain: expected one (define ...)")
    d = Domain(name="")
    parents: dict[str, set[str]] = {"object": set()}
    for sec in top[0][1:]:
        key = sec[0]
        if key == "domain":
            d.name = sec[1]
        elif key == ":types":
            for name, sups in typed_list(sec[1:]):
                parents.setdefault(name, set()).update(s for s in sups if s != name)
                for s in sups:
                    parents.setdefault(s, set())
        elif key == ":constants":
            for name, types in typed_list(sec[1:]):
                d.constants[name] = types
        elif key == ":action":
            name = sec[1]
            body = dict(zip(sec[2::2], sec[3::2]))
            params = typed_list(body.get(":parameters", []))
            pre = _literals(body.get(":precondition", []), f"action {name}")
            add, delete, cost = _effects(body.get(":effect", []), f"action {name}")
            d.actions[name] = Action(name, params, pre, add, delete, cost)
        elif key in (":derived", ":durative-action"):
            raise Unsupported(f"domain: {key} is not supported by plancheck")
    for t in parents:                       # transitive closure of the type hierarchy
        seen, todo = {t}, [t]
        while todo:
            for p in parents.get(todo.pop(), ()):
                if p not in seen:
                    seen.add(p)
                    todo.append(p)
        seen.add("object")
        d.supertypes[t] = seen
    return d


@dataclass
class Problem:
    objects: dict[str, tuple[str, ...]]
    init: set[tuple[str, ...]]
    goal: list[tuple[bool, tuple[str, ...]]]


def parse_problem(text: str, domain: Domain) -> Problem:
    top = parse_sexpr(text)
    if len(top) != 1 or top[0][:1] != ["define"]:
        raise CheckError("problem: expected one (define ...)")
    objects = dict(domain.constants)
    init: set[tuple[str, ...]] = set()
    goal: list = []
    for sec in top[0][1:]:
        key = sec[0]
        if key == ":objects":
            objects.update(typed_list(sec[1:]))
        elif key == ":init":
            for atom in sec[1:]:
                if atom and atom[0] == "=":       # (= (total-cost) 0): numeric, ignored
                    continue
                init.add(tuple(atom))
        elif key == ":goal":
            goal = _literals(sec[1], "goal")
    return Problem(objects, init, goal)


# --------------------------------------------------------------------------- plans

def read_plan(text: str) -> list[tuple[str, ...]]:
    """IPC plan: one '(action arg ...)' per line, ';' comments; also 'N: (a b)'."""
    steps = []
    for line in text.splitlines():
        line = line.split(";", 1)[0].strip().lower()
        if not line:
            continue
        if "(" not in line or ")" not in line:
            raise CheckError(f"plan: cannot read line {line!r}")
        inner = line[line.index("(") + 1:line.rindex(")")]
        steps.append(tuple(inner.split()))
    return steps


@dataclass
class Verdict:
    valid: bool
    length: int
    cost: int
    reason: str = ""


def _holds(lit: tuple[bool, tuple[str, ...]], state: set) -> bool:
    positive, atom = lit
    truth = (atom[1] == atom[2]) if atom[0] == "=" else (atom in state)
    return truth == positive


def check(domain: Domain, problem: Problem, plan: list[tuple[str, ...]]) -> Verdict:
    """Simulate the plan from the initial state; deletes apply before adds."""
    state = set(problem.init)
    cost = 0
    for i, step in enumerate(plan, 1):
        name, args = step[0], step[1:]
        act = domain.actions.get(name)
        if act is None:
            return Verdict(False, len(plan), cost, f"step {i} {step}: unknown action")
        if len(args) != len(act.params):
            return Verdict(False, len(plan), cost, f"step {i} {step}: wrong arity")
        binding = {}
        for (var, ptypes), obj in zip(act.params, args):
            if obj not in problem.objects:
                return Verdict(False, len(plan), cost, f"step {i} {step}: unknown object {obj}")
            otypes = problem.objects[obj]
            ok = any(pt in domain.supertypes.get(ot, {ot, "object"})
                     for ot in otypes for pt in ptypes)
            if not ok:
                return Verdict(False, len(plan), cost,
                               f"step {i} {step}: {obj} is not of type {'/'.join(ptypes)}")
            binding[var] = obj

        def ground(atom):
            return tuple(binding.get(x, x) for x in atom)

        for positive, atom in act.pre:
            g = ground(atom)
            if not _holds((positive, g), state):
                lit = "(" + " ".join(g) + ")"
                return Verdict(False, len(plan), cost,
                               f"step {i} {step}: precondition {'' if positive else 'not '}{lit} "
                               f"is false")
        for atom in act.delete:
            state.discard(ground(atom))
        for atom in act.add:
            state.add(ground(atom))
        cost += act.cost if act.cost else 0
    unit = all(a.cost == 0 for a in domain.actions.values())
    if unit:
        cost = len(plan)
    for lit in problem.goal:
        if not _holds(lit, state):
            return Verdict(False, len(plan), cost, f"goal {lit} not satisfied at the end")
    return Verdict(True, len(plan), cost)


def check_files(domain_file: str | Path, problem_file: str | Path,
                plan_file: str | Path) -> Verdict:
    dom = parse_domain(Path(domain_file).read_text())
    prob = parse_problem(Path(problem_file).read_text(), dom)
    return check(dom, prob, read_plan(Path(plan_file).read_text()))


def main(argv: list[str]) -> int:
    if len(argv) != 3:
        print("usage: plancheck.py DOMAIN PROBLEM PLAN", file=sys.stderr)
        return 2
    try:
        v = check_files(*argv)
    except (OSError, CheckError) as e:
        print(f"plancheck: error: {e}", file=sys.stderr)
        return 2
    print(f"{'valid' if v.valid else 'INVALID'}: {v.length} steps, cost {v.cost}"
          + (f"; {v.reason}" if v.reason else ""))
    return 0 if v.valid else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
