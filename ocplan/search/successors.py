"""Successor generation: which operators are applicable in a state.

``SuccessorGenerator`` builds a decision tree over precondition literals once
per task and compiles it to one Python function, so a state costs one test per
tree node reached instead of one mask test per operator.  ``NaiveSuccessors``
scans every operator; it is the reference the fast one is tested against.

The tree (``ocplan.search.decision_tree``) tests an operator's literals
(positive and negative preconditions) rarest first: literals that rarely hold
(measured on a few seeded random walks) come first, so a failing test prunes
a whole subtree early; ties go to the literal shared by more operators.
"""
from __future__ import annotations

import weakref
from collections.abc import Callable

from ocplan.search.decision_tree import compile_tree, literal_frequencies
from ocplan.search.rent import rent_or_buy
from ocplan.task.strips import GroundTask, bits


def indexed_applicable(task: GroundTask) -> Callable[[int], list[int]]:
    """``state -> sorted applicable operator ids`` without a tree: each operator
    is filed under its positive precondition needed by the fewest operators
    (as a rule a rarely true fact), and a state checks only the operators filed
    under its true facts.  It takes far less to build than the compiled tree
    and answers far faster than a full scan.  The latest task's index is
    kept, so the search and the plan post-processing build it once."""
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

    _latest_index[0], _latest_index[1] = weakref.ref(task), applicable
    return applicable


_latest_index: list = [None, None]  # [weak reference to a task, its index function]


class NaiveSuccessors:
    """Scans every operator: slow, obviously correct, the parity reference."""

    def __init__(self, task: GroundTask) -> None:
        self._ops = list(zip(range(len(task.operators)), task.pre_mask, task.neg_mask))

    def __call__(self, state: int) -> list[int]:
        return [o for o, pm, nm in self._ops if (state & pm) == pm and not (state & nm)]


# The tree saves a little per call over the operator index but costs a lot
# to compile, so it pays off only after thousands of calls.  The index answers
# until the time spent in it reaches INDEX_SECONDS_PER_LITERAL per tree
# literal, about the tree's compilation time (ski rental).  Measured on the
# Xeon (36 IPC and sat tasks, bench/results/tree-rent.md): compilation 4.5-56
# us per literal, median 14; the tree answers in 0.1-0.65 of the index's time
# (parking: 1.1).  The earlier 4 us compiled tetris p02's tree (2 s) after
# 0.4 s in the index, which the tree would have saved back after 100,000 states.
INDEX_SECONDS_PER_LITERAL = 12e-6


class SuccessorGenerator:
    """Applicable operators of a state (a new list per call, deterministic order).

    Calls are answered by the operator index (``indexed_applicable``) until the
    time spent there reaches about half the tree's compilation time; then the
    decision tree is compiled and answers from there on (``ocplan.search.rent``).
    ``compile_after=N`` instead compiles after the N-th call (0: at once).
    """

    def __init__(self, task: GroundTask, compile_after: int | None = None) -> None:
        self.task = task
        self.n_ops = len(task.operators)
        self.source: str | None = None
        self._tree: Callable[[int], list[int]] | None = None
        literals = sum(len(op.pre) + len(op.pre_neg) for op in task.operators)
        self._fn = rent_or_buy(lambda: indexed_applicable(task), self._compile,
                               literals * INDEX_SECONDS_PER_LITERAL, compile_after=compile_after)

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

        freq = literal_frequencies(lits)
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
