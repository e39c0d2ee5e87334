"""A wall-clock limit for work that has no budget checks of its own.

The searches check their ``Budget`` as they go; instantiation and plan
post-processing do not (a join or a neighbourhood graph can run for seconds
between any two points where a check would fit).  ``time_limit(seconds)``
bounds such a block with an interval timer: when it expires, ``OutOfTime`` is
raised wherever the block is.  It needs SIGALRM and the main thread (where
Python delivers signals); elsewhere (Windows, a worker thread) the block runs
unbounded, as before.  The previous SIGALRM handler and timer are restored.

The timer repeats every ``REPEAT_S`` after it first expires: an exception
raised where Python cannot pass it on (a ``__del__`` or a weakref callback run
by the garbage collector at that moment prints "Exception ignored" and drops
it) would otherwise leave the block running unbounded.  A one-shot timer hung
the test suite once this way (instantiation ran on after its 0.5 s, right
after a test that had left Dask objects for the collector).
"""
from __future__ import annotations


class OutOfTime(Exception):
    """The time limit of a ``time_limit`` block expired inside it."""


REPEAT_S = 0.05


class time_limit:
    def __init__(self, seconds: float | None) -> None:
        self.seconds = seconds
        self._old = None
        self._active = False

    def __enter__(self) -> "time_limit":
        if self.seconds is None:
            return self
        import signal
        import threading

        if not hasattr(signal, "setitimer") or threading.current_thread() is not threading.main_thread():
            return self
        if self.seconds <= 0:
            raise OutOfTime()

        def expire(signum, frame, exit_code=type(self).__exit__.__code__):
            # Not on the way into __exit__ itself: the repeat can fire while a
            # stopped block unwinds, and raising before __exit__'s first line
            # would leave the timer running after the block.
            if self._active and frame.f_code is not exit_code:
                raise OutOfTime()

        self._old = signal.signal(signal.SIGALRM, expire)
        self._active = True
        signal.setitimer(signal.ITIMER_REAL, self.seconds, REPEAT_S)
        return self

    def __exit__(self, *exc) -> bool:
        self._active = False
        if self._old is not None:
            import signal

            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, self._old)
            self._old = None
        return False
