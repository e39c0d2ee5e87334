"""Evaluating axioms: the derived facts of a state.

``derive_function(axioms, derived)`` returns ``state -> state``: the derived
bits cleared, then the rules of each stratum applied to a fix point (rules
``head <- body, not body_neg``; a negated derived fact always belongs to an
earlier stratum, so it is final when read).

This runs once per generated state of an ADL task, so it is compiled: the
rules of a stratum become straight-line Python (one ``if`` per rule on int
masks), in an order where a rule comes after the rules deriving its body
facts.  A stratum without cycles among its derived facts then needs one pass;
one with cycles (recursive rules) loops until a pass changes nothing.
"""
from __future__ import annotations

from collections.abc import Callable

# Beyond this many rules the generated source gets slow to compile; an
# interpreted loop over mask tuples does the same work.
MAX_COMPILED_RULES = 20_000


def derive_function(axioms, derived: tuple[int, ...]) -> Callable[[int], int]:
    keep = ~_mask(derived)
    strata: dict[int, list] = {}
    for ax in axioms:
        strata.setdefault(ax.stratum, []).append(ax)
    layers = []
    for level in sorted(strata):
        rules, acyclic = _ordered(strata[level])
        layers.append(([(_mask(a.body), _mask(a.body_neg), 1 << a.head) for a in rules], acyclic))
    if len(axioms) > MAX_COMPILED_RULES:
        return _interpreted(layers, keep)
    return _compiled(layers, keep)


def _mask(ids) -> int:
    m = 0
    for i in ids:
        m |= 1 << i
    return m


def _ordered(rules: list) -> tuple[list, bool]:
    """``rules`` so that a rule follows those deriving its body's facts
    (Kahn's algorithm on heads, ties in the given order), and whether that
    order has no cycles."""
    by_head: dict[int, list] = {}
    for r in rules:
        by_head.setdefault(r.head, []).append(r)
    waiting = {h: {f for r in rs for f in r.body if f in by_head and f != h}
               for h, rs in by_head.items()}
    users: dict[int, list[int]] = {}
    for h, needs in waiting.items():
        for f in needs:
            users.setdefault(f, []).append(h)
    ready = [h for h in by_head if not waiting[h]]
    order: list[int] = []
    while ready:
        h = ready.pop()
        order.append(h)
        for u in users.get(h, ()):
            waiting[u].discard(h)
            if not waiting[u]:
                ready.append(u)
    acyclic = len(order) == len(by_head) and all(
        h not in r.body for rs in by_head.values() for r in rs for h in (r.head,))
    if len(order) < len(by_head):
        done = set(order)
        order += [h for h in by_head if h not in done]
    return [r for h in order for r in by_head[h]], acyclic


def _compiled(layers, keep: int) -> Callable[[int], int]:
    lines = ["def derive(state):", f"    s = state & {keep}"]
    for rules, acyclic in layers:
        body = []
        for pre, neg, head in rules:
            test = f"s & {pre} == {pre}" if pre & (pre - 1) else (f"s & {pre}" if pre else "True")
            test = f"({test})" if " == " in test else test
            if neg:
                test += f" and not s & {neg}"
            body.append(f"if not s & {head} and {test}: s |= {head}")
        if acyclic:
            lines += ["    " + b for b in body]
        else:
            lines += ["    while True:", "        before = s"]
            lines += ["        " + b for b in body]
            lines += ["        if s == before:", "            break"]
    lines.append("    return s")
    namespace: dict = {}
    exec(compile("\n".join(lines) + "\n", "<ocplan axioms>", "exec"), namespace)
    return namespace["derive"]


def _interpreted(layers, keep: int) -> Callable[[int], int]:
    def derive(state: int, layers=layers, keep=keep) -> int:
        s = state & keep
        for rules, acyclic in layers:
            changed = True
            while changed:
                changed = False
                for pre, neg, head in rules:
                    if not s & head and (s & pre) == pre and not s & neg:
                        s |= head
                        changed = True
                if acyclic:
                    break
        return s

    return derive
