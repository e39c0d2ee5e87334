"""What every heuristic declares, and the state decoder relaxations share.

A heuristic is built once per task.  Searches call ``heuristic.function``
(a bare function ``state -> int | math.inf``, bound to a local name in the hot
loop); heuristics with preferred operators also offer
``heuristic.preferred_function``: ``state -> (h, preferred operator ids)``.
"""
from __future__ import annotations

import math
from collections.abc import Callable

from ocplan.task.strips import GroundTask

INF = math.inf


class Heuristic:
    """Base class: subclasses set the class attributes and ``self.function``."""

    name: str = ""
    admissible: bool = False            # never overestimates the optimal cost
    consistent: bool = False            # h(s) <= c(o) + h(o(s))
    preferred_operators: bool = False   # offers preferred_function
    # h = inf only for true dead ends: pruning such states loses no solution.
    safe_dead_ends: bool = True
    supports_negative_conditions: bool = True  # sound (if weaker) with pre_neg/goal_neg

    function: Callable[[int], float]
    preferred_function: Callable[[int], tuple[float, list[int]]] | None = None

    def __init__(self, task: GroundTask) -> None:
        self.task = task

    def __call__(self, state: int) -> float:
        return self.function(state)

    def __repr__(self) -> str:
        return f"<heuristic {self.name}>"


# Decoding a bitmask state into its fact ids.  Per byte position a table maps the
# byte's value to the fact ids it holds: one C-level list extension per
# non-zero byte (about 3 us for 40 facts of 400, half of a bit-twiddling loop).
_TABLE_LIMIT_BYTES = 256  # up to 2048 facts: tables of 256 x 256 tuples at most

_BYTE_BITS = tuple(tuple(k for k in range(8) if b >> k & 1) for b in range(256))


_decoders: dict[int, Callable[[int], list[int]]] = {}


def make_decoder(n_facts: int) -> Callable[[int], list[int]]:
    """A function ``state -> sorted list of the fact ids set in state``.  One per
    fact count is kept: its tables take milliseconds to build (8 ms for 440
    facts) and the heuristic, the successor generator and the plan
    post-processing of a task all need one."""
    decode = _decoders.get(n_facts)
    if decode is None:
        if len(_decoders) >= 8:  # a bounded cache: tables of big tasks weigh megabytes
            _decoders.clear()
        decode = _decoders[n_facts] = _build_decoder(n_facts)
    return decode


def _build_decoder(n_facts: int) -> Callable[[int], list[int]]:
    nbytes = max(1, (n_facts + 7) // 8)
    if nbytes <= _TABLE_LIMIT_BYTES:
        tables = tuple(tuple([tuple([o + k for k in bb]) for bb in _BYTE_BITS])
                       for o in range(0, 8 * nbytes, 8))

        def decode(state: int, tables=tables, nbytes=nbytes, zip=zip) -> list[int]:
            out: list[int] = []
            for table, byte in zip(tables, state.to_bytes(nbytes, "little")):
                if byte:
                    out += table[byte]
            return out

        return decode

    byte_bits = _BYTE_BITS

    def decode_large(state: int, byte_bits=byte_bits, nbytes=nbytes) -> list[int]:
        out: list[int] = []
        base = -8
        for byte in state.to_bytes(nbytes, "little"):
            base += 8
            if byte:
                for k in byte_bits[byte]:
                    out.append(base + k)
        return out

    return decode_large
