"""ocplan.experiments.executors: every job once, whatever runs it; a dead worker costs one job."""
import os
from pathlib import Path

import pytest

from ocplan.errors import InputError
from ocplan.experiments.executors import Crashed, run_all


def square_or_die(job):
    """Dies on ``n == 5`` always, and on ``n == 3`` the first time (a marker file remembers)."""
    n, marker = job
    if n == 3 and not Path(marker).exists():
        Path(marker).write_text("died once")
        os._exit(1)
    if n == 5:
        os._exit(1)
    return n * n


def _run(jobs, **options):
    got = {}
    run_all(square_or_die, jobs, lambda job, result: got.setdefault(job[0], result), **options)
    return got


def test_in_process_and_local_pool_give_the_same_results(tmp_path):
    jobs = [(i, str(tmp_path / "unused")) for i in (0, 1, 2, 4, 6)]
    assert _run(jobs) == _run(jobs, workers=2) == {i: i * i for i, _ in jobs}


def test_a_dead_worker_is_retried_and_only_a_job_that_always_kills_it_is_lost(tmp_path):
    jobs = [(i, str(tmp_path / "marker")) for i in range(8)]
    got = _run(jobs, workers=2)
    assert sorted(got) == list(range(8))
    assert isinstance(got.pop(5), Crashed)
    assert got == {i: i * i for i in range(8) if i != 5}  # 3 died once and was retried


def test_dask_needs_a_scheduler(monkeypatch):
    monkeypatch.delenv("DASK_SCHEDULER_ADDRESS", raising=False)
    with pytest.raises(InputError, match="--scheduler"):
        run_all(square_or_die, [(0, "x")], lambda j, r: None, executor="dask")


def test_dask_cluster_runs_every_job_once():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        got = {}
        run_all(square_or_die, [(i, "x") for i in (0, 1, 2, 4)], lambda job, r: got.setdefault(job[0], r),
                executor="dask", scheduler=cluster.scheduler_address)
    assert got == {0: 0, 1: 1, 2: 4, 4: 16}
