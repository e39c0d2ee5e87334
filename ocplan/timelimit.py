"""Time and memory limits for work that has no budget checks of its own.

The searches check their ``Budget`` as they go; parsing, instantiation and
plan post-processing do not (a join or a neighbourhood graph can run for
seconds between any two points where a check would fit).
``time_limit(seconds, memory_mb)`` bounds such a block with an interval timer:
when the time is up ``OutOfTime`` is raised wherever the block is, and when
the process's peak resident memory exceeds ``memory_mb`` (read every
``REPEAT_S``, as ``Budget`` reads it) ``OutOfMemoryLimit``.  It needs SIGALRM
and the main thread (where Python delivers signals); elsewhere (Windows, a
worker thread) the block runs unbounded, as before.  The previous SIGALRM
handler and timer are restored.

The timer repeats every ``REPEAT_S`` after it first expires: an exception
raised where Python cannot pass it on (a ``__del__`` or a weakref callback run
by the garbage collector at that moment prints "Exception ignored" and drops
it) would otherwise leave the block running unbounded.  A one-shot timer hung
the test suite once this way (instantiation ran on after its 0.5 s, right
after a test that had left Dask objects for the collector).
"""
from __future__ import annotations

import time
from contextlib import contextmanager


#: The hard memory backstop's room above ``--memory-limit`` (MiB; or 5 % of
#: it, whichever is larger): ``cap_process_memory``.
HARD_CAP_SLACK_MB = 16.0


def cap_process_memory(memory_mb: float) -> tuple[int, int] | None:
    """In ocplan's own process (``ocplan solve``): a hard backstop under the
    timer's reading of the peak resident memory.  One C call (a dict or set
    doubling its table, a sort) can allocate tens of MiB before the timer's
    next 50 ms tick is handled, so the timer alone stopped a grounding at 187
    MiB under ``--memory-limit 150`` (bench/results/limits.md).  The soft
    RLIMIT_DATA (on Linux since 4.7: the heap and private anonymous mappings,
    within a few MiB of the resident memory of a Python process without
    threads) is set to the limit plus ``HARD_CAP_SLACK_MB``; an allocation
    beyond it raises MemoryError, which every stage reports as MEMOUT.  Only
    where /proc/self/status shows the data size, and never below what the
    process already holds plus the slack (a limit already exceeded is the
    timer's to report, at once).  Returns the limits it replaced, or None
    when it set none."""
    from ocplan.search.budget import process_status_mb

    data_mb = process_status_mb(b"VmData")
    if data_mb is None:
        return None
    import resource

    slack = max(HARD_CAP_SLACK_MB, 0.05 * memory_mb)
    cap_mb = memory_mb + slack
    if cap_mb < data_mb + slack:
        return None
    soft, hard = resource.getrlimit(resource.RLIMIT_DATA)
    cap = int(cap_mb * 2 ** 20)
    if hard != resource.RLIM_INFINITY:
        cap = min(cap, hard)
    if soft == resource.RLIM_INFINITY or cap < soft:
        resource.setrlimit(resource.RLIMIT_DATA, (cap, hard))
        return soft, hard
    return None


@contextmanager
def process_memory_capped(memory_mb: float | None):
    """``cap_process_memory`` for the block only (nothing when ``memory_mb`` is
    None): what follows (writing the plan, validating it in PyBullet) is not
    part of the limited work and runs without the cap."""
    replaced = cap_process_memory(memory_mb) if memory_mb is not None else None
    try:
        yield
    finally:
        if replaced is not None:
            import resource

            resource.setrlimit(resource.RLIMIT_DATA, replaced)


class OutOfTime(Exception):
    """The time limit of a ``time_limit`` block expired inside it."""


class OutOfMemoryLimit(Exception):
    """The memory limit of a ``time_limit`` block was exceeded inside it."""


REPEAT_S = 0.05


class time_limit:
    def __init__(self, seconds: float | None, memory_mb: float | None = None) -> None:
        self.seconds = seconds
        self.memory_mb = memory_mb
        self._old = None
        self._active = False

    def __enter__(self) -> "time_limit":
        if self.seconds is None and self.memory_mb is None:
            return self
        import signal
        import threading

        if not hasattr(signal, "setitimer") or threading.current_thread() is not threading.main_thread():
            return self
        if self.seconds is not None and self.seconds <= 0:
            raise OutOfTime()
        memory_mb = self.memory_mb
        if memory_mb is not None:
            from ocplan.search.budget import peak_rss_mb

            if peak_rss_mb() > memory_mb:
                raise OutOfMemoryLimit()
        deadline = None if self.seconds is None else time.perf_counter() + self.seconds

        def expire(signum, frame, exit_code=type(self).__exit__.__code__):
            # Not on the way into __exit__ itself: the repeat can fire while a
            # stopped block unwinds, and raising before __exit__'s first line
            # would leave the timer running after the block.
            if not self._active or frame.f_code is exit_code:
                return
            if deadline is not None and time.perf_counter() >= deadline - 0.005:
                raise OutOfTime()  # (5 ms: the timer's clock is not perf_counter's)
            if memory_mb is not None and peak_rss_mb() > memory_mb:
                raise OutOfMemoryLimit()

        self._old = signal.signal(signal.SIGALRM, expire)
        self._active = True
        # With a memory limit the timer ticks from the start, else it first
        # fires at the deadline.
        first = self.seconds if memory_mb is None else min(self.seconds or REPEAT_S, REPEAT_S)
        signal.setitimer(signal.ITIMER_REAL, first, REPEAT_S)
        return self

    def __exit__(self, *exc) -> bool:
        self._active = False
        if self._old is not None:
            import signal

            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, self._old)
            self._old = None
        return False
