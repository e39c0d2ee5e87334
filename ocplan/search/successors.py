"""Successor generation: which operators are applicable in a state.

``SuccessorGenerator`` builds a decision tree over precondition literals once
per task and compiles it to one Python function, so a state costs one test per
tree node reached instead of one mask test per operator.  ``NaiveSuccessors``
scans every operator; it is the reference the fast one is tested against.

Tree shape: every operator's literals (positive and negative preconditions)
are sorted by a global rank (most frequent literal first).  A node holds the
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

from ocplan.task.strips import GroundTask

# Literal encoding used while building the tree: 2*f for "fact f holds",
# 2*f + 1 for "fact f does not hold".
MAX_DEPTH = 40  # literals per operator tested in the tree; the rest by masks


class NaiveSuccessors:
    """Scans every operator: slow, obviously correct, the parity reference."""

    def __init__(self, task: GroundTask) -> None:
        self._ops = list(zip(range(len(task.operators)), task.pre_mask, task.neg_mask))

    def __call__(self, state: int) -> list[int]:
        return [o for o, pm, nm in self._ops if (state & pm) == pm and not (state & nm)]


class SuccessorGenerator:
    """Compiled decision tree; ``gen(state)`` returns the applicable operator ids
    in ascending id order within each tree leaf (the order is deterministic)."""

    def __init__(self, task: GroundTask) -> None:
        self.n_ops = len(task.operators)
        self.source = _generate_source(task)
        namespace: dict = {}
        exec(compile(self.source, "<ocplan successor tree>", "exec"), namespace)
        self._fn: Callable[[int], list[int]] = namespace["applicable"]

    @property
    def function(self) -> Callable[[int], list[int]]:
        """The bare compiled function (bind it to a local in hot loops)."""
        return self._fn

    def __call__(self, state: int) -> list[int]:
        return self._fn(state)


def _literals(task: GroundTask) -> list[list[int]]:
    return [
        [2 * f for f in op.pre] + [2 * f + 1 for f in op.pre_neg]
        for op in task.operators
    ]


def _generate_source(task: GroundTask) -> str:
    lits = _literals(task)
    freq: dict[int, int] = {}
    for ls in lits:
        for lit in ls:
            freq[lit] = freq.get(lit, 0) + 1
    # Most frequent literal first: operators share long prefixes near the root.
    # Ties by literal id keep the tree independent of dict order.
    order = sorted(freq, key=lambda lit: (-freq[lit], lit))
    rank = {lit: i for i, lit in enumerate(order)}
    seqs = [sorted(set(ls), key=rank.__getitem__) for ls in lits]

    nbytes = max(1, (task.n_facts + 7) // 8)
    out: list[str] = [
        "def applicable(state):",
        f"    b = state.to_bytes({nbytes}, 'little')",
        "    r = []",
    ]
    pre_mask, neg_mask = task.pre_mask, task.neg_mask

    def emit(ops: list[int], depth: int, indent: str) -> None:
        done = [o for o in ops if len(seqs[o]) == depth]
        if len(done) == 1:
            out.append(f"{indent}r.append({done[0]})")
        elif done:
            out.append(f"{indent}r += {tuple(done)!r}")
        rest = [o for o in ops if len(seqs[o]) > depth]
        if depth == MAX_DEPTH:
            # Past the depth cap: test the whole masks (correct, if slower).
            for o in rest:
                out.append(f"{indent}if (state & {pre_mask[o]}) == {pre_mask[o]}"
                           f" and not state & {neg_mask[o]}:")
                out.append(f"{indent}    r.append({o})")
            return
        groups: dict[int, list[int]] = {}
        for o in rest:
            groups.setdefault(seqs[o][depth], []).append(o)
        for lit in sorted(groups, key=rank.__getitem__):
            fact, negative = lit >> 1, lit & 1
            test = f"b[{fact >> 3}] & {1 << (fact & 7)}"
            out.append(f"{indent}if {'not ' if negative else ''}{test}:")
            emit(groups[lit], depth + 1, indent + "    ")

    emit(list(range(len(task.operators))), 0, "    ")
    out.append("    return r")
    return "\n".join(out) + "\n"
