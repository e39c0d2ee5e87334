"""Relaxed reachability: which ground actions can ever become applicable.

This is Fast Downward's translator idea without its Datalog files.  Delete
effects and negative preconditions on fluents are ignored (the relaxation),
so an atom, once reached, stays reached.  Starting from the initial state, a
queue of newly reached atoms drives a fix point: when an atom is taken from
the queue it *triggers* every action schema with a positive precondition on
its predicate; the atom binds that precondition and the schema's other
positive preconditions are joined against the atoms processed so far.  Each
complete binding that passes the checks (types, statics, equality, and the
mutex precondition pairs of proved invariants, ``ocplan.task.invariants``)
is a reachable ground action; its add effects are queued.  A binding is found when
the last of its precondition atoms is processed, so nothing is enumerated
twice on purpose; the few duplicates (an atom matching two preconditions) are
filtered by a per-schema set.

Everything inside the join works on plain tuples and lists:

* A *binding* is a list of slots.  Slots ``0 .. n_params-1`` hold the schema's
  parameters; after them come preset slots holding constants (domain
  constants used in the schema, and predicate names so that a ground atom is
  a single ``itemgetter`` call), then scratch slots.
* A compiled precondition or effect is ``(predicate, slots)``.
* A join *plan* is a list of steps; each step enumerates candidates for some
  still-unbound slots and then runs its *filters*, the checks whose slots have
  all become bound.  The order is greedy: fully bound atoms (pure checks)
  first, then the atom with the most bound arguments, statics before
  fluents.  Parameters in no positive precondition come last, bound by an
  equality or enumerated over their type's objects.

The input is the small normalized form built by ``ocplan.task.instantiate``
(``LiftedAction``), not the AST, so this module knows nothing about PDDL
syntax.
"""
from __future__ import annotations

from operator import itemgetter
from collections.abc import Callable, Iterable

from ocplan.records import Record

# Step kinds.
ENUM_ATOM = 0   # look candidates up in a predicate index
ENUM_OBJECT = 1  # a parameter in no positive precondition: every object of its type
BIND_EQUAL = 2  # a parameter fixed by an equality precondition

# Filter kinds.
HAS_ATOM = 0     # a fully bound positive precondition holds
LACKS_ATOM = 1   # a fully bound negative static precondition holds
IS_A = 2         # a parameter's value has the parameter's type
SAME = 3         # (= a b)
DIFFERENT = 4    # (not (= a b))
NOT_MUTEX = 5    # two preconditions that an invariant forbids together (ocplan.task.invariants)


class LiftedAction(Record):
    """A schema in the shape the join needs.  Terms are slot indices (see the
    module docstring); ``slot_values`` has the preset value of every slot
    (``None`` for parameters)."""

    name: str
    n_params: int
    slot_values: tuple                       # len == number of slots
    param_types: tuple                       # per parameter: frozenset of objects, or None (any)
    param_objects: tuple                     # per parameter: sorted objects of its type
    pos: tuple                               # ((pred, slots), ...) positive preconditions
    neg_static: tuple                        # ((pred, slots), ...) negative, on static predicates
    neg_fluent: tuple                        # ((pred, slots), ...) negative, on fluents
    equal: tuple                             # ((slot, slot), ...)
    different: tuple                         # ((slot, slot), ...)
    add: tuple                               # ((pred, slots), ...)
    delete: tuple                            # ((pred, slots), ...)
    # Mutex precondition pairs: ((key slot pairs), (other slot pairs), always
    # different).  A binding is rejected when every key pair holds equal
    # values and the atoms differ (always, or in some other pair).
    mutex: tuple = ()


def tuple_getter(slots: tuple) -> Callable[[list], tuple]:
    """A fast callable mapping a binding to ``tuple(binding[s] for s in slots)``."""
    if len(slots) == 0:
        return lambda b: ()
    if len(slots) == 1:
        s = slots[0]
        return lambda b: (b[s],)
    return itemgetter(*slots)


def atom_getter(pred_slot: int, slots: tuple) -> Callable[[list], tuple]:
    """A callable mapping a binding to the ground atom ``(pred, value, ...)``;
    ``pred_slot`` is the preset slot holding the predicate name."""
    return tuple_getter((pred_slot, *slots))


def _key_getter(positions: tuple) -> Callable:
    """Index keys: a bare value for one position, a tuple for several (the
    same shape ``itemgetter`` gives, on bindings and on argument tuples)."""
    return itemgetter(*positions)


class _AtomStore:
    """The processed atoms of every predicate: a set of argument tuples for
    membership tests and, per lookup pattern, a dict from the values at the
    bound positions to the rows of values at the free positions."""

    def __init__(self) -> None:
        self.members: dict[str, set] = {}
        # pred -> list of (key_fn or None, row_fn, container)
        self._indexes: dict[str, list] = {}
        self._by_pattern: dict[tuple, object] = {}

    def member_set(self, pred: str) -> set:
        return self.members.setdefault(pred, set())

    def index(self, pred: str, arity: int, bound: tuple) -> object:
        """The index for looking ``pred`` up with argument positions ``bound``
        known: a list of rows when nothing is bound, else a dict."""
        pattern = (pred, bound)
        found = self._by_pattern.get(pattern)
        if found is not None:
            return found
        free = tuple(p for p in range(arity) if p not in bound)
        row_fn = itemgetter(*free)
        key_fn = _key_getter(bound) if bound else None
        container: object = {} if bound else []
        self._by_pattern[pattern] = container
        self._indexes.setdefault(pred, []).append((key_fn, row_fn, container))
        for args in sorted(self.members.get(pred, ())):
            self._insert(key_fn, row_fn, container, args)
        return container

    @staticmethod
    def _insert(key_fn, row_fn, container, args: tuple) -> None:
        if key_fn is None:
            container.append(row_fn(args))
        else:
            key = key_fn(args)
            rows = container.get(key)
            if rows is None:
                container[key] = [row_fn(args)]
            else:
                rows.append(row_fn(args))

    def add(self, pred: str, args: tuple) -> bool:
        members = self.members.setdefault(pred, set())
        if args in members:
            return False
        members.add(args)
        for key_fn, row_fn, container in self._indexes.get(pred, ()):
            self._insert(key_fn, row_fn, container, args)
        return True


def _passes(filters: tuple, b: list) -> bool:
    for f in filters:
        kind = f[0]
        if kind == IS_A:
            if b[f[1]] not in f[2]:
                return False
        elif kind == HAS_ATOM:
            if f[2](b) not in f[1]:
                return False
        elif kind == DIFFERENT:
            if b[f[1]] == b[f[2]]:
                return False
        elif kind == SAME:
            if b[f[1]] != b[f[2]]:
                return False
        elif kind == LACKS_ATOM:
            if f[2](b) in f[1]:
                return False
        elif kind == NOT_MUTEX:
            _, key_pairs, other_pairs, always_different = f
            for x, y in key_pairs:
                if b[x] != b[y]:
                    break
            else:
                if always_different:
                    return False
                for x, y in other_pairs:
                    if b[x] != b[y]:
                        return False
    return True


def _run(steps: tuple, depth: int, b: list, emit: Callable[[list], None]) -> None:
    """Extend binding ``b`` through ``steps[depth:]`` and emit every complete one."""
    if depth == len(steps):
        emit(b)
        return
    kind, source, key_fn, outs, filters = steps[depth]
    nxt = depth + 1
    if kind == ENUM_ATOM:
        rows = source if key_fn is None else source.get(key_fn(b))
        if not rows:
            return
    elif kind == ENUM_OBJECT:
        rows = source
    else:  # BIND_EQUAL: one candidate, the value of another slot
        rows = (b[source],)
    if len(outs) == 1:
        s = outs[0]
        for row in rows:
            b[s] = row
            if filters and not _passes(filters, b):
                continue
            _run(steps, nxt, b, emit)
    elif len(outs) == 2:
        s0, s1 = outs
        for v0, v1 in rows:
            b[s0] = v0
            b[s1] = v1
            if filters and not _passes(filters, b):
                continue
            _run(steps, nxt, b, emit)
    else:
        for row in rows:
            for s, v in zip(outs, row):
                b[s] = v
            if filters and not _passes(filters, b):
                continue
            _run(steps, nxt, b, emit)


class _Planner:
    """Builds join plans for one lifted action."""

    def __init__(self, action: LiftedAction, store: _AtomStore, complete: frozenset,
                 static_init: dict[str, set]):
        self.action = action
        self.store = store
        self.complete = complete
        self.static_init = static_init
        self.n_slots = len(action.slot_values)

    def plan(self, trigger: int | None) -> tuple[tuple, tuple, tuple, tuple, int]:
        """Returns (binds, checks, filters, steps, n_slots) for a join that starts
        from positive precondition ``trigger`` (or from nothing)."""
        a = self.action
        n = a.n_params
        bound = set(range(n, len(a.slot_values)))  # preset constant slots
        extra_slots = 0
        binds: list = []
        checks: list = []
        if trigger is not None:
            _, slots = a.pos[trigger]
            for position, s in enumerate(slots):
                if s in bound:
                    checks.append((position, s))
                else:
                    binds.append((position, s))
                    bound.add(s)
        # Pending checks: each becomes a filter as soon as its slots are bound.
        pending: list[tuple[frozenset, tuple]] = []
        for p in range(n):
            if a.param_types[p] is not None:
                pending.append((frozenset((p,)), (IS_A, p, a.param_types[p])))
        for x, y in a.equal:
            pending.append((frozenset((x, y)), (SAME, x, y)))
        for x, y in a.different:
            pending.append((frozenset((x, y)), (DIFFERENT, x, y)))
        for pred, slots in a.neg_static:
            pending.append((frozenset(slots), (LACKS_ATOM, self.static_init.get(pred, set()),
                                               tuple_getter(slots))))
        for key_pairs, other_pairs, always_different in a.mutex:
            used = frozenset(s for pair in (*key_pairs, *other_pairs) for s in pair)
            pending.append((used, (NOT_MUTEX, key_pairs, other_pairs, always_different)))
        remaining = [i for i in range(len(a.pos)) if i != trigger]

        def ready_filters() -> list:
            out = []
            for entry in list(pending):
                if entry[0] <= bound:
                    out.append(entry[1])
                    pending.remove(entry)
            return out

        first_filters = ready_filters()
        steps: list[list] = []

        def add_filters(fs: list) -> None:
            if steps:
                steps[-1][4].extend(fs)
            else:
                first_filters.extend(fs)

        while remaining:
            best = min(remaining, key=lambda i: self._order_key(i, bound))
            remaining.remove(best)
            pred, slots = a.pos[best]
            unbound_positions = [p for p, s in enumerate(slots) if s not in bound]
            if not unbound_positions:
                add_filters([(HAS_ATOM, self.store.member_set(pred), tuple_getter(slots))])
                continue
            bound_positions = tuple(p for p, s in enumerate(slots) if s in bound)
            index = self.store.index(pred, len(slots), bound_positions)
            key_fn = _key_getter(tuple(slots[p] for p in bound_positions)) if bound_positions else None
            outs: list[int] = []
            dup_filters: list = []
            newly: set[int] = set()
            for p in unbound_positions:
                s = slots[p]
                if s in newly:  # a parameter repeated among the free positions
                    scratch = self.n_slots + extra_slots
                    extra_slots += 1
                    outs.append(scratch)
                    dup_filters.append((SAME, scratch, s))
                else:
                    outs.append(s)
                    newly.add(s)
            bound |= newly
            steps.append([ENUM_ATOM, index, key_fn, tuple(outs), dup_filters + ready_filters()])
        # Parameters in no positive precondition.
        for p in range(n):
            if p in bound:
                continue
            partner = self._equal_partner(p, bound)
            bound.add(p)
            if partner is not None:
                steps.append([BIND_EQUAL, partner, None, (p,), ready_filters()])
            else:
                # The type filter is redundant here: the candidates are exactly
                # the type's objects.
                fs = [f for f in ready_filters() if not (f[0] == IS_A and f[1] == p)]
                steps.append([ENUM_OBJECT, a.param_objects[p], None, (p,), fs])
        assert not pending, "every check must be placed"
        frozen_steps = tuple((k, src, key, outs, tuple(fs)) for k, src, key, outs, fs in steps)
        return (tuple(binds), tuple(checks), tuple(first_filters), frozen_steps,
                self.n_slots + extra_slots)

    def _order_key(self, i: int, bound: set) -> tuple:
        pred, slots = self.action.pos[i]
        n_bound = sum(1 for s in slots if s in bound)
        n_free = len(set(s for s in slots if s not in bound))
        # Checks first, then the most-bound atoms, statics before fluents.
        return (n_free > 0, -n_bound, pred not in self.complete, n_free, i)

    def _equal_partner(self, p: int, bound: set) -> int | None:
        for x, y in self.action.equal:
            if x == p and y in bound:
                return y
            if y == p and x in bound:
                return x
        return None


class Reachability:
    """The fix point's result."""

    __slots__ = ("atoms", "actions")

    def __init__(self, atoms: set, actions: list) -> None:
        self.atoms = atoms        # reached ground atoms (pred, arg, ...) of the non-static predicates
        self.actions = actions    # per lifted action: the set of reachable argument tuples

    def __repr__(self) -> str:
        return f"Reachability(atoms={self.atoms!r}, actions={self.actions!r})"

    def __eq__(self, other: object) -> bool:
        if other.__class__ is self.__class__:
            return (self.atoms, self.actions) == (other.atoms, other.actions)
        return NotImplemented

    __hash__ = None  # mutable


def explore(actions: list[LiftedAction], init: Iterable[tuple], static_preds: frozenset,
            complete_preds: frozenset) -> Reachability:
    """Run the relaxed-reachability fix point.

    ``init`` holds ground atoms ``(pred, arg, ...)``.  ``static_preds`` are the
    predicates in no effect (their atoms are the initial ones and are not
    reported); ``complete_preds`` (a superset) are those in no add effect, whose
    atoms are all known before the fix point starts.
    """
    store = _AtomStore()
    static_init: dict[str, set] = {}
    reached: set = set()
    queue: list[tuple] = []
    for atom in init:
        pred, args = atom[0], atom[1:]
        if pred in complete_preds:
            store.add(pred, args)
            if pred in static_preds:
                static_init.setdefault(pred, set()).add(args)
            elif atom not in reached:
                reached.add(atom)
        elif atom not in reached:
            reached.add(atom)
            queue.append(atom)

    found: list[set] = [set() for _ in actions]
    triggers: dict[str, list] = {}
    start_plans: list = []

    for ai, action in enumerate(actions):
        planner = _Planner(action, store, complete_preds, static_init)
        emit = _make_emitter(action, found[ai], reached, queue)
        fluent_positions = [i for i, (pred, _) in enumerate(action.pos) if pred not in complete_preds]
        if not fluent_positions:
            start_plans.append((action, planner.plan(None), emit))
            continue
        for i in fluent_positions:
            binds, checks, filters, steps, n_slots = planner.plan(i)
            pred = action.pos[i][0]
            base = list(action.slot_values) + [None] * (n_slots - len(action.slot_values))
            triggers.setdefault(pred, []).append((base, binds, checks, filters, steps, emit))

    for action, (binds, checks, filters, steps, n_slots), emit in start_plans:
        b = list(action.slot_values) + [None] * (n_slots - len(action.slot_values))
        if not filters or _passes(filters, b):
            _run(steps, 0, b, emit)

    qi = 0
    while qi < len(queue):
        atom = queue[qi]
        qi += 1
        pred = atom[0]
        args = atom[1:]
        store.add(pred, args)
        for base, binds, checks, filters, steps, emit in triggers.get(pred, ()):
            b = base.copy()
            for position, s in binds:
                b[s] = args[position]
            ok = True
            for position, s in checks:
                if b[s] != args[position]:
                    ok = False
                    break
            if not ok or (filters and not _passes(filters, b)):
                continue
            _run(steps, 0, b, emit)
    return Reachability(reached, found)


def _make_emitter(action: LiftedAction, found: set, reached: set,
                  queue: list) -> Callable[[list], None]:
    """The callback for a complete binding: record the ground action once and
    queue its new add effects."""
    n = action.n_params
    args_of = itemgetter(*range(n)) if n > 1 else (lambda b: (b[0],)) if n == 1 else (lambda b: ())
    add_getters = tuple(atom_getter(ps, slots) for ps, slots in _with_pred_slots(action, action.add))
    # An action whose negative precondition is one of its own positive
    # preconditions can never be applied: do not let it reach anything.
    neg_preds = {pred for pred, _ in action.neg_fluent}
    clash_pos = tuple(atom_getter(ps, slots) for ps, slots in _with_pred_slots(action, action.pos)
                      if action.slot_values[ps] in neg_preds)
    clash_neg = tuple(atom_getter(ps, slots) for ps, slots in _with_pred_slots(action, action.neg_fluent))

    def emit(b: list) -> None:
        args = args_of(b)
        if args in found:
            return
        if clash_pos:
            positives = {g(b) for g in clash_pos}
            if any(g(b) in positives for g in clash_neg):
                return
        found.add(args)
        for g in add_getters:
            atom = g(b)
            if atom not in reached:
                reached.add(atom)
                queue.append(atom)

    return emit


def _with_pred_slots(action: LiftedAction, atoms: tuple) -> list[tuple[int, tuple]]:
    """(slot holding the predicate name, argument slots) for each atom."""
    where: dict[str, int] = {}
    for s in range(action.n_params, len(action.slot_values)):
        where.setdefault(action.slot_values[s], s)
    return [(where[pred], slots) for pred, slots in atoms]
