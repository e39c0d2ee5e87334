"""Successor generation: which operators are applicable in a state.

``SuccessorGenerator`` builds a decision tree over precondition literals once
per task and compiles it to one Python function, so a state costs one test per
tree node reached instead of one mask test per operator.  ``NaiveSuccessors``
scans every operator; it is the reference the fast one is tested against.

Tree shape: every operator's literals (positive and negative preconditions)
are sorted by a global rank: literals that rarely hold first (measured on a
few seeded random walks), so a failing test prunes a whole subtree early; ties
go to the literal shared by more operators.  A node holds the
operators that have consumed the same literal prefix; operators with no
literal left are applicable once the node is reached, the others are grouped
by their next literal, one ``if`` per group.  Groups sit side by side, so the
nesting depth is the number of literals of one operator (capped, see
``MAX_DEPTH``) and not the number of facts.

The generated code tests bits on ``s.to_bytes(...)``: indexing a ``bytes``
object and masking with a small int allocates nothing, whereas ``s & (1 << k)``
builds a new big int per test.
"""
from __future__ import annotations

from collections.abc import Callable

from ocplan.task.strips import GroundTask, bits

# Literal encoding used while building the tree: 2*f for "fact f holds",
# 2*f + 1 for "fact f does not hold".
MAX_DEPTH = 40  # literals per operator tested in the tree; the rest by masks


def indexed_applicable(task: GroundTask) -> Callable[[int], list[int]]:
    """``state -> sorted applicable operator ids`` without a tree: each operator
    is filed under its positive precondition needed by the fewest operators
    (as a rule a rarely true fact), and a state checks only the operators filed
    under its true facts.  Built in ~25 ms for 18k operators, ~0.1 ms per state
    there (a full scan: ~2 ms; the compiled tree: ~0.8 s to build).  The
    latest task's index is kept, so the search and the plan post-processing
    build it once."""
    ref, fn = _latest_index
    if ref is not None and ref() is task:
        return fn
    n = task.n_facts
    filed: list[list[tuple[int, int, int]]] = [[] for _ in range(n)]
    free = []
    for o, key in enumerate(task.key_preconditions()):
        if key >= 0:
            filed[key].append((o, task.pre_mask[o], task.neg_mask[o]))
        else:
            free.append((o, task.neg_mask[o]))
    from ocplan.search.heuristics.base import make_decoder

    decode = make_decoder(n)

    def applicable(state, filed=filed, free=free, decode=decode):
        r = [o for o, nm in free if not state & nm]
        for f in decode(state):
            for o, pm, nm in filed[f]:
                if (state & pm) == pm and not state & nm:
                    r.append(o)
        r.sort()
        return r

    import weakref

    _latest_index[0], _latest_index[1] = weakref.ref(task), applicable
    return applicable


_latest_index: list = [None, None]  # [weak reference to a task, its index function]


class NaiveSuccessors:
    """Scans every operator: slow, obviously correct, the parity reference."""

    def __init__(self, task: GroundTask) -> None:
        self._ops = list(zip(range(len(task.operators)), task.pre_mask, task.neg_mask))

    def __call__(self, state: int) -> list[int]:
        return [o for o, pm, nm in self._ops if (state & pm) == pm and not (state & nm)]


# The tree costs 6-12 us per literal to compile (oc stacking, 102k literals:
# 0.64 s) and saves 1-40 us per call over the operator index, so it pays off
# only after thousands of calls (measured break-even: 1.7k on tpp p06, 16k on
# oc stacking).  The index answers until the time spent in it reaches
# TREE_SECONDS_PER_LITERAL per literal, about half the compilation (as in ski
# rental; half, because searches that get that far tend to go on: blind A* on
# paper-16 makes 71k calls).
TREE_SECONDS_PER_LITERAL = 4e-6


class SuccessorGenerator:
    """Applicable operators of a state (a new list per call, deterministic order).

    Calls are answered by the operator index (``indexed_applicable``) until the
    time spent there reaches about half the tree's compilation time; then the
    decision tree is compiled and answers from there on (``ocplan.search.rent``).
    ``compile_after=N`` instead compiles after the N-th call (0: at once).
    """

    def __init__(self, task: GroundTask, compile_after: int | None = None) -> None:
        from ocplan.search.rent import rent_or_buy

        self.task = task
        self.n_ops = len(task.operators)
        self.source: str | None = None
        self._tree: Callable[[int], list[int]] | None = None
        literals = sum(len(op.pre) + len(op.pre_neg) for op in task.operators)
        self._fn = rent_or_buy(lambda: indexed_applicable(task), self._compile,
                               literals * TREE_SECONDS_PER_LITERAL, after_calls=compile_after)

    def _compile(self) -> Callable[[int], list[int]]:
        task = self.task
        pre_mask, neg_mask = task.pre_mask, task.neg_mask
        lits = [[2 * f for f in op.pre] + [2 * f + 1 for f in op.pre_neg]
                for op in task.operators]

        def leaf(ops: list[int]) -> list[str]:
            return [f"r.append({ops[0]})"] if len(ops) == 1 else [f"r += {tuple(ops)!r}"]

        def deep(o: int) -> list[str]:
            return [f"if (state & {pre_mask[o]}) == {pre_mask[o]} and not state & {neg_mask[o]}:",
                    f"    r.append({o})"]

        freq: dict[int, int] = {}
        for ls in lits:
            for lit in ls:
                freq[lit] = freq.get(lit, 0) + 1
        prob = sample_fact_probabilities(task)

        def rarest_first(lit: int) -> tuple:
            p = prob[lit >> 1]
            return (round(1 - p if lit & 1 else p, 1), -freq[lit], lit)

        # Sorted: ascending ids, as the scan gives them, so the search's tie-breaking
        # does not depend on the tree's shape or on when it was compiled.
        self.source, self._tree = compile_tree(
            "applicable", lits, task.n_facts, ["r = []"], leaf, deep, "r", key=rarest_first,
            epilogue=("r.sort()",))
        return self._tree

    @property
    def function(self) -> Callable[[int], list[int]]:
        """The function to bind to a local name in hot loops."""
        return self._fn

    @property
    def compiled(self) -> bool:
        return self._tree is not None

    def __call__(self, state: int) -> list[int]:
        return self._fn(state)


def sample_fact_probabilities(task: GroundTask, n_states: int = 100, walk: int = 30,
                              seed: int = 0) -> list[float]:
    """How often each fact holds in states met on seeded random walks from the
    initial state (naive successors; deterministic)."""
    import random

    rng = random.Random(seed)
    naive = NaiveSuccessors(task)
    counts = [0] * task.n_facts
    seen = 0
    while seen < n_states:
        s = task.init
        for _ in range(walk):
            ops = naive(s)
            if not ops:
                break
            s = task.apply(s, rng.choice(ops))
            seen += 1
            for f in bits(s):
                counts[f] += 1
        if not task.operators or not naive(task.init):
            break
    return [c / max(1, seen) for c in counts]


def compile_tree(name: str, literals: list[list[int]], n_facts: int, init: list[str],
                 leaf: Callable[[list[int]], list[str]], deep: Callable[[int], list[str]],
                 result: str, key: Callable[[int], object] | None = None,
                 epilogue: tuple[str, ...] = ()) -> tuple[str, Callable]:
    """Compile a decision tree over the items' literals to ``name(state)``.

    ``literals[i]`` are item i's conditions (2*f: f holds, 2*f + 1: f does not);
    ``leaf(items)`` gives the code run when all of ``items``' literals hold,
    ``deep(item)`` the code (with its own test) for an item whose literals go
    past ``MAX_DEPTH``; ``init`` lines start the function, ``result`` is returned.
    Returns the source and the function.
    """
    freq: dict[int, int] = {}
    for ls in literals:
        for lit in ls:
            freq[lit] = freq.get(lit, 0) + 1
    # Most frequent literal first: items share long prefixes near the root.
    # Ties by literal id keep the tree independent of dict order.
    order = sorted(freq, key=key or (lambda lit: (-freq[lit], lit)))
    rank = {lit: i for i, lit in enumerate(order)}
    seqs = [sorted(set(ls), key=rank.__getitem__) for ls in literals]

    nbytes = max(1, (n_facts + 7) // 8)
    out: list[str] = [f"def {name}(state):", f"    b = state.to_bytes({nbytes}, 'little')"]
    out += ["    " + line for line in init]

    def emit(items: list[int], depth: int, indent: str) -> None:
        done = [i for i in items if len(seqs[i]) == depth]
        if done:
            out.extend(indent + line for line in leaf(done))
        rest = [i for i in items if len(seqs[i]) > depth]
        if depth == MAX_DEPTH:
            # Past the depth cap: the items test their own whole masks.
            for i in rest:
                out.extend(indent + line for line in deep(i))
            return
        groups: dict[int, list[int]] = {}
        for i in rest:
            groups.setdefault(seqs[i][depth], []).append(i)
        ordered = sorted(groups, key=rank.__getitem__)
        # Positive tests on the same byte share one test of the whole byte
        # (``if (x := b[i]):``): a zero byte skips all of them at once.
        by_byte: dict[int, list[int]] = {}
        for lit in ordered:
            if not lit & 1:
                by_byte.setdefault(lit >> 4, []).append(lit)
        var = f"x{depth}"
        for lit in ordered:
            fact = lit >> 1
            if lit & 1:
                out.append(f"{indent}if not b[{fact >> 3}] & {1 << (fact & 7)}:")
                body(groups[lit], depth, indent + "    ")
                continue
            shared = by_byte.pop(fact >> 3, None)
            if shared is None:
                continue  # emitted with the first literal of its byte
            if len(shared) == 1:
                out.append(f"{indent}if b[{fact >> 3}] & {1 << (fact & 7)}:")
                body(groups[lit], depth, indent + "    ")
                continue
            out.append(f"{indent}if {var} := b[{fact >> 3}]:")
            mark = len(out)
            for member in shared:
                out.append(f"{indent}    if {var} & {1 << ((member >> 1) & 7)}:")
                body(groups[member], depth, indent + "        ")
            if len(out) == mark:
                out.pop()

    def body(items: list[int], depth: int, indent: str) -> None:
        """The subtree under a test just emitted; drops the test if empty."""
        mark = len(out)
        emit(items, depth + 1, indent)
        if len(out) == mark:
            out.pop()

    emit(list(range(len(literals))), 0, "    ")
    out += ["    " + line for line in epilogue]
    out.append(f"    return {result}")
    source = "\n".join(out) + "\n"
    namespace: dict = {}
    exec(compile(source, f"<ocplan {name} tree>", "exec"), namespace)
    return source, namespace[name]
