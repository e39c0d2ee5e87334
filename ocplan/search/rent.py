"""Rent or buy (ski rental) for the compiled decision trees.

A compiled tree (applicable operators, relaxed steps) answers faster than an
operator index, but costs milliseconds to a second to build, which pays off
only when enough calls follow; most searches end after a few hundred.  So
``rent_or_buy`` answers with the cheap function and times it until the time
spent there reaches the rent (about the fast function's estimated build
time), then builds the fast one.  Both give the same answers, only the speed
differs, so timing decides nothing but speed: results never depend on it.

A caller that can name everything the answers depend on (``memo``, e.g. a
task's operators and goals, but not its initial state) gets the function
chosen for an equal key earlier in the process at once, with no rent: the
stacking experiment solves hundreds of scenes of one size, which differ only
in their initial states.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Hashable
from time import perf_counter


# Functions chosen by ``memo`` key, the most recent few (each holds a task's
# tables: the compiled tree of an 18,240-operator task is a few MiB).
_CHOSEN: dict[Hashable, Callable] = {}
_CHOSEN_SIZE = 4


# The end of the running search's time budget (``perf_counter`` seconds), set
# by ``ocplan.search.budget.Budget``: nothing is bought when its build would
# end past it (about ``rent`` seconds from now).  A compilation cannot be
# interrupted (the ``compile`` builtin holds off signals), so a tree started
# just before the time limit would hold the limit's backstop timer past its
# allowance (bench/results/limits.md); the cheap function answers until the end.
_deadline = [math.inf]


def set_deadline(deadline: float) -> None:
    _deadline[0] = deadline


def _remember(key: Hashable, fn: Callable) -> None:
    _CHOSEN.pop(key, None)
    while len(_CHOSEN) >= _CHOSEN_SIZE:
        del _CHOSEN[next(iter(_CHOSEN))]  # the oldest
    _CHOSEN[key] = fn


def rent_or_buy(make_cheap: Callable[[], Callable], buy: Callable[[], Callable], rent: float,
                calibrate: int = 0, compile_after: int | None = None,
                memo: Hashable | None = None) -> Callable:
    """A function ``x -> cheap(x)`` (``cheap = make_cheap()``) that switches to
    ``buy()``'s function.

    - ``rent``: seconds spent in ``cheap`` before ``buy()`` is called;
    - ``calibrate=N``: the fast function is not always faster, so after
      buying, the next N calls run both, timed, and the faster one is kept;
    - ``compile_after=N`` (tests, fixed rules): no timing, buy after the N-th
      call; 0 buys at once and returns the fast function itself (``cheap``
      is then never made);
    - ``memo``: a hashable key of everything the answers depend on: once a
      function is chosen for it, a later call with an equal key returns that
      function at once (not with ``compile_after``).
    """
    if compile_after is not None and compile_after <= 0:
        return buy()
    if compile_after is None and memo is not None:
        known = _CHOSEN.get(memo)
        if known is not None:
            _remember(memo, known)  # now the most recent
            return known
    cheap = make_cheap()
    chosen: list = [None]  # the function answering from now on, once decided
    if compile_after is not None:
        calls = [0]

        def counted(x, chosen=chosen, calls=calls, cheap=cheap):
            f = chosen[0]
            if f is not None:
                return f(x)
            calls[0] += 1
            if calls[0] >= compile_after:
                chosen[0] = buy()
            return cheap(x)

        return counted

    spent = [0.0]

    def choose(fn: Callable) -> None:
        chosen[0] = fn
        if memo is not None:
            _remember(memo, fn)

    def calibrating(fast: Callable) -> Callable:
        """Answers by ``cheap``, times both, chooses after ``calibrate`` calls."""
        times = [0.0, 0.0, 0]  # seconds in cheap, seconds in fast, calls

        def timing_both(x):
            t0 = perf_counter()
            out = cheap(x)
            t1 = perf_counter()
            fast(x)
            times[0] += t1 - t0
            times[1] += perf_counter() - t1
            times[2] += 1
            if times[2] >= calibrate:
                choose(fast if times[1] < times[0] else cheap)
            return out

        return timing_both

    def timed(x, chosen=chosen, spent=spent, cheap=cheap, perf_counter=perf_counter,
              deadline=_deadline):
        f = chosen[0]
        if f is not None:
            return f(x)
        t = perf_counter()
        out = cheap(x)
        now = perf_counter()
        spent[0] += now - t
        if spent[0] >= rent and now + rent < deadline[0]:
            if calibrate:
                chosen[0] = calibrating(buy())
            else:
                choose(buy())
        return out

    return timed
