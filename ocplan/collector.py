"""Python's cyclic garbage collector paused while a task is built.

Parsing and instantiation allocate hundreds of thousands of small containers
(tokens, AST nodes, operators) that all stay alive; the collector scans them
again and again as they accumulate and frees nothing.  Paused, parsing and
instantiating nomystery-sat11 p03 (a 500 KB problem) takes 16 % less CPU
time, tidybot and parking 7-8 % less.  The few reference cycles made meanwhile
are collected after the block, as usual, so memory stays bounded.  Nested
blocks and a collector the caller had disabled are left as they were.
"""
from __future__ import annotations

import gc


class collector_paused:
    """``with collector_paused(): ...``: no cyclic garbage collection inside;
    ``hold()`` inside: none after it either (a process about to end)."""

    __slots__ = ("_was_enabled",)

    def __enter__(self) -> "collector_paused":
        self._was_enabled = gc.isenabled()
        gc.disable()
        return self

    def hold(self) -> None:
        self._was_enabled = False

    def __exit__(self, *exc) -> None:
        if self._was_enabled:
            gc.enable()
