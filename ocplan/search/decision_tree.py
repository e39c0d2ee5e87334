"""Decision trees over precondition literals, compiled to one Python function.

Used by the successor generator (``ocplan.search.successors``: which
operators apply) and by the relaxed step of the bitmask layers
(``ocplan.search.heuristics.layers``: the union of the applicable operators'
add effects): a state costs one test per tree node reached instead of one
mask test per operator.

A literal is ``2*f`` for "fact f holds" and ``2*f + 1`` for "fact f does not
hold".  Every item's literals are sorted by one global rank (by default the
literal shared by more items first), so items share long prefixes near the
root.  A node holds the items that have consumed the same literal prefix;
items with no literal left are done once the node is reached, the others are
grouped by their next literal, one ``if`` per group.  Groups sit side by side,
so the nesting depth is the number of literals of one item (capped, see
``MAX_DEPTH``) and not the number of facts.

The generated code tests bits on ``s.to_bytes(...)``: indexing a ``bytes``
object and masking with a small int allocates nothing, whereas ``s & (1 << k)``
builds a new big int per test.
"""
from __future__ import annotations

from collections.abc import Callable

# Literals per item tested in the tree; the rest by the item's own masks
# (``deep``), so that the generated code stays within Python's nesting limit.
MAX_DEPTH = 40


def literal_frequencies(literals: list[list[int]]) -> dict[int, int]:
    """How many items have each literal."""
    freq: dict[int, int] = {}
    for ls in literals:
        for lit in ls:
            freq[lit] = freq.get(lit, 0) + 1
    return freq


def compile_tree(name: str, literals: list[list[int]], n_facts: int, init: list[str],
                 leaf: Callable[[list[int]], list[str]], deep: Callable[[int], list[str]],
                 result: str, key: Callable[[int], object] | None = None,
                 epilogue: tuple[str, ...] = (),
                 guard: Callable[[list[int]], str | None] | None = None) -> tuple[str, Callable]:
    """Compile a decision tree over the items' literals to ``name(state)``.

    ``literals[i]`` are item i's conditions; ``leaf(items)`` gives the code run
    when all of ``items``' literals hold, ``deep(item)`` the code (with its own
    test) for an item whose literals go past ``MAX_DEPTH``; ``init`` lines
    start the function, ``epilogue`` lines end it, ``result`` is returned;
    ``key`` orders the literals (default: most frequent first, ties by id, so
    the tree does not depend on dict order).  Returns the source and the
    function.
    """
    freq = literal_frequencies(literals)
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
        if guard is not None:
            cond = guard(items)
            if cond:
                out[-1] = f"{out[-1][:-1]} and {cond}:"
        mark = len(out)
        emit(items, depth + 1, indent)
        if len(out) == mark:
            out.pop()

    emit(list(range(len(literals))), 0, "    ")
    out += ["    " + line for line in epilogue]
    out.append(f"    return {result}")
    source = "\n".join(out) + "\n"
    namespace: dict = {}
    exec(_compiled(source, name), namespace)
    return source, namespace[name]


# Compiled code by source text, the most recent few: tasks that differ only in
# their initial state (the stacking experiment's hundreds of scenes of one size)
# give the same trees, and compiling one costs about as much as building it
# (0.5 s of 1.2 s for a 4-block oc task's relaxed step).
_CODE_CACHE: dict[str, object] = {}
_CODE_CACHE_SIZE = 4


def _compiled(source: str, name: str):
    code = _CODE_CACHE.pop(source, None)
    if code is None:
        code = compile(source, f"<ocplan {name} tree>", "exec")
        while len(_CODE_CACHE) >= _CODE_CACHE_SIZE:
            del _CODE_CACHE[next(iter(_CODE_CACHE))]  # the oldest
    _CODE_CACHE[source] = code  # (re)inserted as the newest
    return code
