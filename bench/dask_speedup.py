"""Speed-up of `ocplan experiment scalability` on a Dask cluster: 2 workers against 1.

Starts a real Dask cluster on loopback for each run (`dask scheduler` and N
`dask worker --nworkers 1 --nthreads 1` processes from the venv), runs

    ocplan experiment scalability --instances N --blocks B --executor dask --scheduler tcp://127.0.0.1:PORT

as a subprocess, times its wall clock, and stops the cluster.  The same run
with `--executor local --jobs 1` and `--jobs 2` is the reference.  Every run's
rows must be the same as the first's (the columns that do not depend on
timing: plan length, expansions, validity, status), or the script says which
differ and exits 1.

    OCPLAN_VENV=/tmp/ov python bench/dask_speedup.py --instances 40

Writes bench/results/dask-speedup.md (and prints it).
"""
from __future__ import annotations

import argparse
import csv
import os
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from harness import BENCH_DIR, OCPLAN, VENV, code_version, machine_note

STABLE = ("instance", "encoding", "config", "plan_length", "optimal", "expanded", "valid", "status", "seed")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for_workers(address: str, n: int, timeout: float = 60.0) -> None:
    """Block until the scheduler at ``address`` has ``n`` workers (asks with the venv's distributed)."""
    code = ("import sys, distributed; c = distributed.Client(sys.argv[1], timeout=30); "
            "c.wait_for_workers(int(sys.argv[2]), timeout=float(sys.argv[3])); c.close()")
    subprocess.run([str(VENV / "bin" / "python"), "-c", code, address, str(n), str(timeout)],
                   check=True, timeout=timeout + 30)


def start_cluster(workers: int, log_dir: Path) -> tuple[str, list[subprocess.Popen]]:
    dask = str(VENV / "bin" / "dask")
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    log = (log_dir / "cluster.log").open("a")
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard"], stdout=log, stderr=log)]
    for _ in range(workers):
        procs.append(subprocess.Popen([dask, "worker", address, "--nworkers", "1", "--nthreads", "1",
                                       "--no-dashboard", "--local-directory", str(log_dir)],
                                      stdout=log, stderr=log))
    wait_for_workers(address, workers)
    return address, procs


def stop_cluster(procs: list[subprocess.Popen]) -> None:
    for p in reversed(procs):
        p.terminate()
    for p in procs:
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()


def run_experiment(out: Path, instances: int, blocks: int, executor_args: list[str]) -> float:
    cmd = [str(OCPLAN), "experiment", "scalability", "--instances", str(instances), "--blocks", str(blocks),
           "--seed", "0", "--out", str(out), *executor_args]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    seconds = time.perf_counter() - t0
    if proc.returncode != 0:
        sys.exit(f"dask_speedup: {' '.join(cmd)} failed ({proc.returncode}):\n{proc.stderr[-2000:]}")
    return seconds


def stable_rows(out: Path) -> list[dict[str, str]]:
    with (out / "results.csv").open() as f:
        return [{k: r[k] for k in STABLE} for r in csv.DictReader(f)]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--instances", type=int, default=40)
    ap.add_argument("--blocks", type=int, default=4)
    ap.add_argument("--skip-local", action="store_true", help="Only the two Dask runs.")
    ap.add_argument("--out", type=Path, default=BENCH_DIR / "results" / "dask-speedup.md")
    args = ap.parse_args()

    machine = machine_note()
    runs: list[tuple[str, float]] = []
    reference = None
    with tempfile.TemporaryDirectory(prefix="dask-speedup-") as tmp:
        tmp_dir = Path(tmp)
        plans = [("local, 1 job", None, ["--executor", "local", "--jobs", "1"]),
                 ("local, 2 jobs", None, ["--executor", "local", "--jobs", "2"]),
                 ("dask, 1 worker", 1, None), ("dask, 2 workers", 2, None)]
        if args.skip_local:
            plans = plans[2:]
        for k, (label, workers, executor_args) in enumerate(plans):
            out = tmp_dir / f"run{k}"
            procs: list[subprocess.Popen] = []
            if workers:
                address, procs = start_cluster(workers, tmp_dir)
                executor_args = ["--executor", "dask", "--scheduler", address]
            try:
                seconds = run_experiment(out, args.instances, args.blocks, executor_args)
            finally:
                stop_cluster(procs)
            rows = stable_rows(out)
            if reference is None:
                reference = rows
            elif rows != reference:
                differ = sum(a != b for a, b in zip(rows, reference)) + abs(len(rows) - len(reference))
                sys.exit(f"dask_speedup: {label} gave {differ} rows unlike the first run's")
            runs.append((label, seconds))
            print(f"{label}: {seconds:.1f} s", file=sys.stderr)

    by_label = dict(runs)
    lines = ["# Dask speed-up of `ocplan experiment scalability`", "",
             f"`OCPLAN_VENV={VENV} python bench/dask_speedup.py --instances {args.instances} --blocks {args.blocks}"
             f"{' --skip-local' if args.skip_local else ''}`", "",
             f"- {machine}; ocplan code: {code_version()}",
             f"- {args.instances} instances x 2 encodings, the default configuration; whole-run wall time of "
             "the command, the cluster (scheduler + workers on loopback, 1 thread each) started before it; "
             "every run's rows equal the first's (plan lengths, expansions, validity)", "",
             "| executor | wall s |", "|---|---|", *[f"| {label} | {s:.1f} |" for label, s in runs], ""]
    one, two = by_label.get("dask, 1 worker"), by_label.get("dask, 2 workers")
    if one and two:
        lines.append(f"Speed-up of 2 Dask workers over 1: **{one / two:.2f}x**.")
    if "local, 1 job" in by_label and "local, 2 jobs" in by_label:
        lines.append(f"Speed-up of 2 local jobs over 1: {by_label['local, 1 job'] / by_label['local, 2 jobs']:.2f}x.")
    text = "\n".join(lines) + "\n"
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
