"""Mutex pruning: operators whose preconditions can never hold together.

Relaxed reachability ignores deletes, so it keeps operators such as the oc
domain's ``pick`` with ``?obj-hand = ?obj-loc``, which needs both
``(oc f x air)`` and ``(oc f x loc)``: one face cannot touch two things.  Such
operators are never applicable, but they cost the search a successor test
and mislead relaxation heuristics.  Fast Downward removes them with its
invariant synthesis; this module does a simpler, ground version of it.

A *candidate* is a predicate ``P`` and one argument position ``c``; it claims
"for every value of the other arguments, at most one atom of ``P`` is true"
(for ``oc``: a face of an object touches one thing).  A candidate is proved by
induction over the ground operators: it holds initially, and every operator
applicable in a state satisfying all surviving candidates keeps it:

* an operator whose preconditions contain two different atoms with the same
  key (under some surviving candidate) is never applicable: nothing to check;
* otherwise, each atom it adds must be the only one it adds with that key, and
  it must require and delete an atom with that key (the only one true).

Candidates that fail are dropped and the check repeats until nothing changes,
so the survivors form one jointly inductive invariant.  Operators whose
preconditions violate it are then removed; no plan loses an applicable step.
"""
from __future__ import annotations

from ocplan.task.reachability import LiftedAction
from ocplan.task.strips import GroundAtom, Operator


def lifted_candidates(actions: list[LiftedAction]) -> set[tuple[str, int]]:
    """The candidates worth a ground check, from the schemas alone.

    A candidate (P, c) is kept only if some schema has two positive
    preconditions on P (else it can never show a precondition mutex), and
    every schema that adds an atom of P also requires and deletes an atom of
    P written with the same terms at the key positions (else the ground
    check would fail anyway).  Dropping a candidate is always safe: it only
    means less pruning."""
    useful: set[tuple[str, int]] = set()
    for a in actions:
        preds = [p for p, _ in a.pos]
        for p, slots in a.pos:
            if preds.count(p) > 1:
                useful.update((p, c) for c in range(len(slots)))
    out = set()
    for pred, c in useful:
        if all(_lifted_balanced(a, pred, c) for a in actions):
            out.add((pred, c))
    return out


def _lifted_balanced(a: LiftedAction, pred: str, c: int) -> bool:
    freed = [slots for p, slots in a.delete if p == pred and (p, slots) in a.pos]
    for p, slots in a.add:
        if p != pred or (p, slots) in a.pos:  # adding a precondition changes nothing
            continue
        key = slots[:c] + slots[c + 1:]
        if not any(d[:c] + d[c + 1:] == key for d in freed):
            return False
    return True


def prune_mutex_operators(facts: tuple[GroundAtom, ...], operators: list[Operator],
                          init: set[int], candidates: set[tuple[str, int]]) -> list[Operator]:
    """``operators`` without those whose preconditions are mutex under the
    invariants proved from ``candidates`` ((predicate, counted position)
    pairs).  ``init`` holds the initial fact ids."""
    if not candidates:
        return operators
    by_pred: dict[str, list[int]] = {}
    for pred, c in sorted(candidates):
        by_pred.setdefault(pred, []).append(c)
    cand_id = {pc: i for i, pc in enumerate(sorted(candidates))}
    # fact id -> [(candidate id, key id)], its keys under every candidate of its predicate
    keys_of: list[list[tuple[int, int]]] = []
    key_ids: dict[tuple, int] = {}
    for atom in facts:
        pred, args = atom[0], atom[1:]
        entry = []
        for c in by_pred.get(pred, ()):
            cand = cand_id[(pred, c)]
            key = (cand, *args[:c], *args[c + 1:])
            entry.append((cand, key_ids.setdefault(key, len(key_ids))))
        keys_of.append(entry)
    relevant = [i for i, o in enumerate(operators)
                if any(keys_of[f] for f in o.pre) or any(keys_of[f] for f in o.add)]

    alive = [True] * len(cand_id)
    # The initial state must satisfy each candidate.
    seen: set[int] = set()
    for f in init:
        for cand, key in keys_of[f]:
            if key in seen:
                alive[cand] = False
            seen.add(key)

    changed = True
    while changed and any(alive):
        changed = False
        mutex: set[int] = set()
        for i in relevant:
            o = operators[i]
            keys = [key for f in o.pre for cand, key in keys_of[f] if alive[cand]]
            if len(keys) != len(set(keys)):
                mutex.add(i)  # never applicable while the live candidates hold
                continue
            for cand in _unbalanced(o, keys_of, alive):
                alive[cand] = False
                changed = True
    # After a pass without changes, ``mutex`` is exact for the final invariant.
    if not any(alive) or not mutex:
        return operators
    return [o for i, o in enumerate(operators) if i not in mutex]


def _unbalanced(o: Operator, keys_of: list, alive: list) -> list[int]:
    """The live candidates that applying ``o`` may break."""
    broken = []
    if not o.add:
        return broken
    # Keys whose (only) true atom o requires and deletes.
    delete = set(o.delete)
    freed = {key for f in o.pre if f in delete for cand, key in keys_of[f]}
    added = set()
    for f in o.add:
        for cand, key in keys_of[f]:
            if not alive[cand]:
                continue
            if key in added or key not in freed:
                broken.append(cand)
            added.add(key)
    return broken
