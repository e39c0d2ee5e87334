"""Time and memory budgets, the progress hook, and building the SearchResult.

Searches call ``budget.check(...)`` every ``CHECK_EVERY`` expansions and every
``EVAL_CHECK_EVERY`` heuristic evaluations (powers of two, tested with
``not n & MASK``); it returns a limit status or None, and calls the progress
callback once per ``progress_interval`` expansions.  Nothing is logged inside
search loops.
"""
from __future__ import annotations

import math
import resource
import sys
import time
from collections.abc import Callable

from ocplan.errors import InputError
from ocplan.search.rent import set_deadline
from ocplan.search.result import SearchResult, SearchStats, Status
from ocplan.search.space import make_plan
from ocplan.task.strips import GroundTask

CHECK_EVERY = 256
CHECK_MASK = CHECK_EVERY - 1
# Searches with a heuristic also check every EVAL_CHECK_EVERY evaluations
# (orbit A*: the clock only): one LM-cut call can take milliseconds, up to a
# tenth of a second on the paper's tasks, and a clock read costs 0.1 us.  The
# state cap of a policy's first phase is tested here too, so the value fixes
# where that phase stops (expansion counts): change it only on purpose.
EVAL_CHECK_EVERY = 32
EVAL_CHECK_MASK = EVAL_CHECK_EVERY - 1
# The progress callback is called once per this many expansions (a power of
# two, at least CHECK_EVERY): a few times a second in the fastest searches.
DEFAULT_PROGRESS_INTERVAL = 1 << 14
# ... and at the first check after this many seconds without a report, where
# expansions are slow (hFF on spider or scanalyzer: 30-130 states a second,
# minutes per interval): the display moves, and a search the backstop timer
# stops has recent counts to report.
PROGRESS_EVERY_S = 1.0

# ru_maxrss is in KiB on Linux and in bytes on macOS.
_RSS_UNIT_KB = 1 / 1024 if sys.platform == "darwin" else 1

ProgressCallback = Callable[[dict], None]
# The peak memory is read at most once per this many seconds.
MEMORY_READ_S = 0.01


def process_status_mb(field: bytes) -> float | None:
    """A size field of /proc/self/status (``b"VmHWM"``, ``b"VmData"``) in
    MiB, or None where there is no such file (not Linux)."""
    prefix = field + b":"
    try:
        with open("/proc/self/status", "rb") as status:
            for line in status:
                if line.startswith(prefix):
                    return int(line.split()[1]) / 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def peak_rss_mb() -> float:
    """The process's peak resident memory (MiB).  On Linux, VmHWM of
    /proc/self/status: ru_maxrss survives exec, so a process started by a
    big one (a notebook, a test run) would read its parent's peak as its own
    and stop at once under ``--memory-limit``."""
    peak = process_status_mb(b"VmHWM")
    if peak is not None:
        return peak
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * _RSS_UNIT_KB / 1024


class Budget:
    """Limits of one search run.  ``start`` is taken when the budget is made.
    ``max_states`` caps the stored states; reaching it ends the search with the
    internal ``Status.STATE_LIMIT`` (a policy's phase switch; ``solve_task``
    reports it as MEMOUT)."""

    def __init__(self, time_limit: float | None = None, memory_limit_mb: float | None = None,
                 progress: ProgressCallback | None = None,
                 progress_interval: int = DEFAULT_PROGRESS_INTERVAL,
                 max_states: int | None = None) -> None:
        self.start = time.perf_counter()
        self.deadline = self.start + time_limit if time_limit is not None else math.inf
        set_deadline(self.deadline)  # no tree compilation past it (ocplan.search.rent)
        self.memory_limit_mb = memory_limit_mb
        self._next_memory_read = self.start
        self.max_states = max_states
        self.progress = progress
        if progress_interval < CHECK_EVERY or progress_interval & (progress_interval - 1):
            raise InputError(f"progress interval must be a power of two >= {CHECK_EVERY}, "
                             f"got {progress_interval}")
        self.progress_interval = progress_interval
        self._next_progress = progress_interval
        self._next_progress_at = self.start + PROGRESS_EVERY_S

    def elapsed(self) -> float:
        return time.perf_counter() - self.start

    def check(self, expanded: int, generated: int, evaluated: int, n_states: int) -> Status | None:
        """A limit status when a limit is hit, else None (and maybe report progress)."""
        now = time.perf_counter()
        if now >= self.deadline:
            return Status.TIMEOUT
        if self.max_states is not None and n_states > self.max_states:
            return Status.STATE_LIMIT
        if self.memory_limit_mb is not None and now >= self._next_memory_read:
            self._next_memory_read = now + MEMORY_READ_S  # a read costs about 15 us
            if peak_rss_mb() > self.memory_limit_mb:
                return Status.MEMOUT
        if self.progress is not None and (expanded >= self._next_progress
                                          or now >= self._next_progress_at):
            self._next_progress = expanded - expanded % self.progress_interval \
                + self.progress_interval
            self._next_progress_at = now + PROGRESS_EVERY_S
            self.progress({"expanded": expanded, "generated": generated,
                           "evaluated": evaluated, "states": n_states,
                           "seconds": round(now - self.start, 3)})
        return None

    def timed_out(self) -> bool:
        return time.perf_counter() >= self.deadline


def finish(task: GroundTask, budget: Budget, status: Status, op_ids: list[int] | None,
           expanded: int, generated: int, evaluated: int, n_states: int,
           reopened: int = 0, **extra) -> SearchResult:
    """Package a search outcome (plan from operator ids, statistics)."""
    set_deadline(math.inf)  # the search is over: its limit binds no later tree
    stats = SearchStats(expanded=expanded, generated=generated, evaluated=evaluated,
                        reopened=reopened, search_seconds=budget.elapsed())
    stats.extra["states"] = n_states
    stats.extra.update(extra)
    plan = make_plan(task, op_ids) if op_ids is not None else None
    return SearchResult(status=status, plan=plan, stats=stats)


def exhausted_status(unsafe_pruned: int) -> Status:
    """The status when the open list runs empty."""
    return Status.UNSOLVED_INCOMPLETE if unsafe_pruned else Status.UNSOLVABLE
