"""Where the experiments' independent jobs run: here, or on a Dask cluster.

``run_all(fn, jobs, on_result, executor=...)`` calls ``fn(job)`` for every job
and ``on_result(job, result)`` in the calling process as each one finishes (in
any order), so the caller records rows as they arrive.  The results are the
same whichever executor runs them; only the timings differ.

* ``local`` (the default): this machine; ``workers`` processes (spawned, so
  each starts clean), or the calling process itself for ``workers=1``.  When a
  worker process dies (killed for memory, a crash in a native library), the
  pool is rebuilt and the jobs that were running are retried one at a time; a
  job whose worker died in ``MAX_ATTEMPTS`` attempts (the last ones alone) is
  reported as ``Crashed``.
* ``dask``: a Dask distributed cluster at ``scheduler`` (``tcp://HOST:PORT``;
  default ``$DASK_SCHEDULER_ADDRESS``), through ``distributed.Client``; Dask
  re-runs the job of a worker that died (``retries``).  ``distributed`` is an
  optional extra (``pip install "ocplan[cluster]"``), imported only here and
  only when asked for.  The workers need ocplan installed; jobs carry their
  inputs and results carry their outputs, so workers need no shared disk.

ocplan has no queue or protocol of its own: the process pool and Dask do it.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, Callable, Sequence

from ocplan.errors import InputError

EXECUTORS = ("local", "dask")
#: Dead worker pools a job may have been running in before it counts as crashed
#: (or Dask retries: the same number of attempts).
MAX_ATTEMPTS = 3
SCHEDULER_ENV = "DASK_SCHEDULER_ADDRESS"


@dataclass(frozen=True)
class Crashed:
    """The result of a job whose worker died on every attempt."""
    error: str


def check_executor(executor: str, workers: int, scheduler: str | None) -> None:
    """Raise InputError for options that cannot work, before any job runs."""
    if executor not in EXECUTORS:
        raise InputError(f"unknown executor {executor!r} (expected one of {', '.join(EXECUTORS)})")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InputError(f"--jobs must be a positive whole number, got {workers!r}")
    if executor == "local" and scheduler:
        raise InputError("--scheduler needs --executor dask")


def run_all(fn: Callable[[Any], Any], jobs: Sequence[Any], on_result: Callable[[Any, Any], None], *,
            executor: str = "local", workers: int = 1, scheduler: str | None = None) -> None:
    """``on_result(job, fn(job))`` for every job, as they finish (see the module)."""
    check_executor(executor, workers, scheduler)
    if not jobs:
        return
    if executor == "dask":
        _run_dask(fn, jobs, on_result, scheduler)
    elif workers == 1:
        for job in jobs:
            on_result(job, fn(job))
    else:
        _run_local(fn, jobs, on_result, workers)


def _run_local(fn, jobs, on_result, workers: int) -> None:
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    context = multiprocessing.get_context("spawn")
    queue = list(range(len(jobs)))  # not started yet, in order
    suspects: list[int] = []        # running when a pool died: retried one at a time
    attempts = [0] * len(jobs)
    while queue or suspects:
        isolated = bool(suspects)
        pool = ProcessPoolExecutor(max_workers=1 if isolated else workers, mp_context=context)
        running: dict[Any, int] = {}
        try:
            # At most one job per worker is submitted, so every submitted job is
            # running; after a death the jobs that were running are retried
            # alone, so that only the job that kills its worker runs out of attempts.
            if isolated:
                i = suspects.pop(0)
                attempts[i] += 1
                running[pool.submit(fn, jobs[i])] = i
            while running or (queue and not isolated):
                while queue and not isolated and len(running) < workers:
                    i = queue.pop(0)
                    attempts[i] += 1
                    running[pool.submit(fn, jobs[i])] = i
                done, _ = wait(running, return_when=FIRST_COMPLETED)
                for future in done:
                    result = future.result()  # raises BrokenProcessPool while still in running
                    on_result(jobs[running.pop(future)], result)
        except BrokenProcessPool:
            for i in sorted(running.values()):
                if isolated and attempts[i] >= MAX_ATTEMPTS:
                    on_result(jobs[i], Crashed(f"the worker process died in each of {attempts[i]} attempts"))
                else:
                    suspects.append(i)
        finally:
            pool.shutdown(wait=True, cancel_futures=True)


def _run_dask(fn, jobs, on_result, scheduler: str | None) -> None:
    address = scheduler or os.environ.get(SCHEDULER_ENV)
    if not address:
        raise InputError(f"--executor dask needs --scheduler tcp://HOST:PORT (or ${SCHEDULER_ENV})")
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise InputError('--executor dask needs Dask distributed: pip install "ocplan[cluster]"') from None
    try:
        client = Client(address, timeout="20s")
    except (OSError, TimeoutError) as e:
        raise InputError(f"cannot reach the Dask scheduler: {e}", source=address) from None
    try:
        # As many jobs in flight as the cluster has threads, the next submitted
        # when one ends (as the local pool hands them out): with every job
        # submitted at once the scheduler hands some out ahead, and the run can
        # end with one worker busy on its queue while the others are idle (40
        # 4-block instances on 2 workers: 1.80x over 1 worker that way).
        todo = iter(jobs)
        job_of: dict[str, Any] = {}
        running = as_completed()

        def top_up() -> None:
            # asked again each time: workers may join or leave during the run
            slots = max(1, sum(client.nthreads().values()))
            while len(job_of) < slots:
                job = next(todo, None)
                if job is None:
                    return
                future = client.submit(fn, job, retries=MAX_ATTEMPTS - 1, pure=False)
                job_of[future.key] = job
                running.add(future)

        top_up()
        for future in running:
            job = job_of.pop(future.key)
            try:
                result = future.result()
            except Exception as e:  # a KilledWorker after the retries, or the job's own error
                if type(e).__name__ != "KilledWorker":
                    raise
                result = Crashed(f"the Dask worker died in each of {MAX_ATTEMPTS} attempts")
            top_up()
            on_result(job, result)
    finally:
        client.close()


__all__ = ["Crashed", "EXECUTORS", "check_executor", "run_all"]
