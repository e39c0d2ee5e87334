"""Mutex pruning: operators whose preconditions can never hold together.

Relaxed reachability ignores deletes, so it keeps operators such as the oc
domain's ``pick`` with ``?obj-hand = ?obj-loc``, which needs both
``(oc f x air)`` and ``(oc f x loc)``: one face cannot touch two things.  Such
operators are never applicable, but they cost the search a successor test
and mislead relaxation heuristics.  Fast Downward removes them with its
invariant synthesis; this module does a smaller version of the same idea.

An *invariant group* is a set of *parts* ``(predicate, key positions)``.  It
claims: for every value of the key, at most one atom of the group is true.
The arguments at the key positions form an atom's key; the other positions
are "counted".  Examples: ``{(oc, (0, 1))}`` (face 0 of object 1 touches one
thing); for blocks, ``{(clear, (0,)), (holding, (0,)), (on, (1,))}`` (a block
is clear, held, or has one block on it).

1. Candidates come from the schemas (``lifted_candidates``), as in Fast
   Downward: start from single predicates with at most one counted position;
   when a schema adds an atom of the group without requiring and deleting an
   atom with the same key, try to extend the group with the predicate of one
   of the schema's required-and-deleted atoms.  Only groups that pass this
   schema-level check, and hold in the initial state, are kept.
2. A group is proved on the schemas when it can be (``lifted_proof``, with a
   small unifier that knows the parameters' types and the (in)equality
   preconditions).  Its mutex precondition pairs then become filters inside
   the instantiation join (``mutex_filters``), so those operators are never
   built: this is the fast path, taken by the typed pick/place domains.
3. The other groups are proved on the ground operators
   (``prune_mutex_operators``), by induction: the initial state satisfies the
   group, and every operator applicable in a state satisfying all surviving
   groups keeps them.  An operator whose preconditions hold two different
   atoms with the same key (under a surviving group) is never applicable:
   nothing to check.  Otherwise each atom it adds must be the only one it
   adds with that key, and it must require and delete an atom with that key
   (the only one true).  Groups that fail are dropped and the check repeats
   until nothing changes, so the survivors are one jointly inductive
   invariant; operators whose preconditions violate it are removed.

Either way the removed operators are never applicable in a reachable state,
so no plan loses a step.
"""
from __future__ import annotations

import itertools

from ocplan.task.reachability import LiftedAction
from ocplan.task.strips import GroundAtom, Operator

Part = tuple[str, tuple[int, ...]]  # (predicate, argument positions of the key)
Group = frozenset  # of Part

MAX_CANDIDATES = 500  # groups examined at the schema level, a time bound


def lifted_candidates(actions: list[LiftedAction]) -> list[Group]:
    """The invariant groups worth a ground check, in a deterministic order."""
    arity: dict[str, int] = {}
    fluents: set[str] = set()
    for a in actions:
        for p, slots in (*a.pos, *a.add, *a.delete, *a.neg_fluent):
            arity[p] = len(slots)
        fluents.update(p for p, _ in (*a.add, *a.delete))
    queue: list[Group] = []
    for p in sorted(fluents):
        n = arity[p]
        queue.append(frozenset([(p, tuple(range(n)))]))
        for c in range(n):
            queue.append(frozenset([(p, tuple(i for i in range(n) if i != c))]))
    seen = set(queue)
    passing: list[Group] = []
    head = 0
    while head < len(queue):
        group = queue[head]
        head += 1
        failure = _first_failure(group, actions)
        if failure is None:
            passing.append(group)
            continue
        for refined in _refinements(group, *failure):
            if refined not in seen and len(seen) < MAX_CANDIDATES:
                seen.add(refined)
                queue.append(refined)
    return [g for g in passing if _useful(g, actions)]


def _key(part_positions: tuple[int, ...], slots: tuple[int, ...]) -> tuple[int, ...]:
    return tuple(slots[p] for p in part_positions)


def _first_failure(group: Group, actions: list[LiftedAction]):
    """(action, key terms) of the first add effect that the schema-level check
    cannot balance, or None."""
    parts = dict(group)
    for a in actions:
        freed = {_key(parts[p], slots) for p, slots in a.delete
                 if p in parts and (p, slots) in a.pos}
        for p, slots in a.add:
            if p not in parts or (p, slots) in a.pos:  # adding a precondition changes nothing
                continue
            key = _key(parts[p], slots)
            if key not in freed:
                return a, key
    return None


def _refinements(group: Group, action: LiftedAction, key: tuple[int, ...]):
    """Groups extended by a part that would let ``action`` free ``key``."""
    preds = {p for p, _ in group}
    for p, slots in action.delete:
        if p in preds or (p, slots) not in action.pos:
            continue
        choices = [[i for i, s in enumerate(slots) if s == k] for k in key]
        for positions in itertools.product(*choices):
            if len(set(positions)) == len(positions):
                yield group | {(p, positions)}


def _useful(group: Group, actions: list[LiftedAction]) -> bool:
    """Whether the group can show some precondition pair mutex: two
    preconditions of one schema in the group, not both of a part without
    counted positions and the same predicate (their keys are the atoms)."""
    parts = dict(group)
    for a in actions:
        inside = [(p, slots) for p, slots in a.pos if p in parts]
        for (p1, s1), (p2, s2) in itertools.combinations(inside, 2):
            if p1 != p2 or len(parts[p1]) < len(s1):
                return True
    return False


def initially_true(group: Group, init: set) -> bool:
    """Whether the initial atoms ``(pred, arg, ...)`` satisfy ``group``."""
    parts = dict(group)
    seen = set()
    for atom in init:
        positions = parts.get(atom[0])
        if positions is None:
            continue
        key = tuple(atom[1 + p] for p in positions)
        if key in seen:
            return False
        seen.add(key)
    return True


def lifted_proof(group: Group, actions: list[LiftedAction]) -> bool:
    """Whether every schema keeps ``group`` (given that it holds before), shown
    on the schemas themselves, so that it holds for every ground operator:

    1. each added atom of the group that is not a precondition has the key
       of an atom the schema requires and deletes;
    2. two added atoms of the group whose keys can be equal are then the
       same atom, or the schema's preconditions are mutex in that case (two
       different atoms of the group with one key).

    ``False`` means "not shown"; the ground check may still prove it."""
    parts = dict(group)
    for a in actions:
        adds = [(p, slots) for p, slots in a.add if p in parts]
        if not adds:
            continue
        freed = {_key(parts[p], slots) for p, slots in a.delete
                 if p in parts and (p, slots) in a.pos}
        for p, slots in adds:
            if (p, slots) not in a.pos and _key(parts[p], slots) not in freed:
                return False
        pos = [(p, slots) for p, slots in a.pos if p in parts]
        for (p1, s1), (p2, s2) in itertools.combinations(adds, 2):
            u = _Unifier(a)
            u.unify(_key(parts[p1], s1), _key(parts[p2], s2))
            if not u.consistent():
                continue  # their keys are never equal
            if p1 == p2 and all(u.same(x, y) for x, y in zip(s1, s2)):
                continue  # then they are one atom
            if not _mutex_under(u, pos, parts):
                return False
    return True


def mutex_filters(groups: list[Group], action: LiftedAction) -> tuple:
    """The precondition pairs of ``action`` that the invariant ``groups`` forbid
    together, as ``LiftedAction.mutex`` entries for the join."""
    out = []
    for group in groups:
        parts = dict(group)
        pos = [(p, slots) for p, slots in action.pos if p in parts]
        for (p1, s1), (p2, s2) in itertools.combinations(pos, 2):
            k1, k2 = _key(parts[p1], s1), _key(parts[p2], s2)
            u = _Unifier(action)
            u.unify(k1, k2)
            if not u.consistent():
                continue  # keys never equal: no conflict
            if p1 == p2 and all(u.same(x, y) for x, y in zip(s1, s2)):
                continue  # equal keys make them one atom
            key_pairs = tuple((x, y) for x, y in zip(k1, k2) if x != y)
            other = ()
            if p1 == p2:
                counted = [i for i in range(len(s1)) if i not in parts[p1]]
                other = tuple((s1[i], s2[i]) for i in counted if s1[i] != s2[i])
            out.append((key_pairs, other, p1 != p2))
    return tuple(dict.fromkeys(out))


def _mutex_under(u: "_Unifier", pos: list, parts: dict) -> bool:
    """Whether, under the unifier, two preconditions of the group have one key
    and are certainly different atoms."""
    for (p1, s1), (p2, s2) in itertools.combinations(pos, 2):
        if not all(u.same(x, y) for x, y in zip(_key(parts[p1], s1), _key(parts[p2], s2))):
            continue
        if p1 != p2:
            return True
        counted = [i for i in range(len(s1)) if i not in parts[p1]]
        if any(u.distinct(s1[i], s2[i]) for i in counted):
            return True
    return False


class _Unifier:
    """Equalities between the slots of one schema (union-find), with what the
    schema knows: its equality and inequality preconditions and the
    parameters' types."""

    def __init__(self, action: LiftedAction):
        self.action = action
        self.parent = list(range(len(action.slot_values)))
        for x, y in action.equal:
            self._union(x, y)

    def find(self, x: int) -> int:
        while self.parent[x] != x:
            self.parent[x] = self.parent[self.parent[x]]
            x = self.parent[x]
        return x

    def _union(self, x: int, y: int) -> None:
        rx, ry = self.find(x), self.find(y)
        if rx != ry:
            self.parent[max(rx, ry)] = min(rx, ry)

    def unify(self, xs: tuple, ys: tuple) -> None:
        """Assume xs[i] = ys[i] for every i."""
        for x, y in zip(xs, ys):
            self._union(x, y)

    def same(self, x: int, y: int) -> bool:
        return self.find(x) == self.find(y)

    def _classes(self) -> dict[int, list[int]]:
        out: dict[int, list[int]] = {}
        for s in range(len(self.parent)):
            out.setdefault(self.find(s), []).append(s)
        return out

    def _constants(self, members: list[int]):
        n = self.action.n_params
        return {self.action.slot_values[s] for s in members if s >= n}

    def _types(self, members: list[int]):
        """The objects a class may stand for (None: any object)."""
        allowed = None
        for s in members:
            if s < self.action.n_params and self.action.param_types[s] is not None:
                t = self.action.param_types[s]
                allowed = t if allowed is None else allowed & t
        return allowed

    def consistent(self) -> bool:
        """Whether some binding satisfies all the equalities."""
        for members in self._classes().values():
            constants = self._constants(members)
            if len(constants) > 1:
                return False
            allowed = self._types(members)
            if allowed is not None:
                if constants and not constants <= allowed:
                    return False
                if not allowed:
                    return False
        return not any(self.same(x, y) for x, y in self.action.different)

    def distinct(self, x: int, y: int) -> bool:
        """Whether slots x and y hold different objects in every binding."""
        rx, ry = self.find(x), self.find(y)
        if rx == ry:
            return False
        classes = self._classes()
        cx, cy = self._constants(classes[rx]), self._constants(classes[ry])
        tx, ty = self._types(classes[rx]), self._types(classes[ry])
        if cx and cy:
            return cx != cy
        if cx:
            return ty is not None and not cx <= ty
        if cy:
            return tx is not None and not cy <= tx
        if tx is not None and ty is not None and not (tx & ty):
            return True
        return any({self.find(a), self.find(b)} == {rx, ry} for a, b in self.action.different)


def prune_mutex_operators(facts: tuple[GroundAtom, ...], operators: list[Operator],
                          init: set[int], groups: list[Group]) -> list[Operator]:
    """``operators`` without those whose preconditions are mutex under the
    invariant groups that the ground check proves.  ``init`` holds the
    initial fact ids."""
    alive, mutex = ground_proof(facts, operators, init, groups)
    if not any(alive) or not mutex:
        return operators
    return [o for i, o in enumerate(operators) if i not in mutex]


def ground_proof(facts: tuple[GroundAtom, ...], operators: list[Operator], init: set[int],
                 groups: list[Group]) -> tuple[list[bool], set[int]]:
    """(which groups are proved, indices of the operators they show mutex)."""
    alive = [True] * len(groups)
    if not groups:
        return alive, set()
    parts_of: dict[str, list[tuple[int, tuple[int, ...]]]] = {}
    for gid, group in enumerate(groups):
        for pred, positions in sorted(group):
            parts_of.setdefault(pred, []).append((gid, positions))
    # fact id -> [(group id, key id)]: its key under every group it belongs to
    keys_of: list[list[tuple[int, int]]] = []
    key_ids: dict[tuple, int] = {}
    for atom in facts:
        args = atom[1:]
        entry = []
        for gid, positions in parts_of.get(atom[0], ()):
            key = (gid, *(args[p] for p in positions))
            entry.append((gid, key_ids.setdefault(key, len(key_ids))))
        keys_of.append(entry)

    # The initial state must satisfy each group.
    seen: set[int] = set()
    for f in init:
        for gid, key in keys_of[f]:
            if key in seen:
                alive[gid] = False
            seen.add(key)

    mutex: set[int] = set()
    changed = True
    while changed and any(alive):
        changed = False
        mutex = set()
        for i, o in enumerate(operators):
            keys = [key for f in o.pre for gid, key in keys_of[f] if alive[gid]]
            if len(keys) != len(set(keys)):
                mutex.add(i)  # never applicable while the live groups hold
                continue
            for gid in _unbalanced(o, keys_of, alive):
                alive[gid] = False
                changed = True
    # After a pass without changes, ``mutex`` is exact for the final invariant.
    return alive, (mutex if any(alive) else set())


def _unbalanced(o: Operator, keys_of: list, alive: list) -> list[int]:
    """The live groups that applying ``o`` may break."""
    added = [(gid, key) for f in o.add for gid, key in keys_of[f] if alive[gid]]
    if not added:
        return []
    # Keys whose (only) true atom o requires and deletes.
    delete = o.delete
    freed = {key for f in o.pre if f in delete for _, key in keys_of[f]}
    broken = []
    seen = set()
    for gid, key in added:
        if key in seen or key not in freed:
            broken.append(gid)
        seen.add(key)
    return broken
