"""The paper's scalability experiment: random stacking instances, oc against hybrid.

Each instance is a random scene of the stacking generator (``ocplan.generate``,
seed = base seed + instance number, the four observer orientations so that both
encodings describe the same scene); it is solved in both encodings with one
planner configuration, every plan is checked by the symbolic validator (which
shares no code with instantiation), and the figures go to ``results.csv`` and
the paper-like plot ``time-vs-length.png`` (computation time per plan length,
log scale).  The problems and plans are written too, so that any row can be
re-run or replayed in PyBullet (``ocplan validate --physics``).

Configurations: ``default`` (``ocplan solve``'s satisficing policy),
``optimal`` (``ocplan solve --optimal``: plan length is then the proven
optimum, so the two encodings of a scene share the x value of the figure), or
one search (``astar-blind``, ``SEARCH:HEURISTIC``).

Each job is one (instance, encoding) solve, self-contained (it carries the
problem text, returns the row and the plan), run by ``ocplan.experiments.executors``
on local processes (``--jobs``) or a Dask cluster (``--executor dask``); the
rows do not depend on where they ran, only the timings do.  Rows are appended
to ``results.partial.csv`` as they arrive; ``--resume`` after an interruption
runs only the jobs missing from it.  ``results.csv`` is written, sorted, at
the end, with ``summary.md`` and the plots (``ocplan.experiments.analysis``).
"""
from __future__ import annotations

import csv
import json
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import click

from ocplan import generate
from ocplan.errors import InputError
from ocplan.experiments.analysis import (plot_paired, plot_time_vs_length, summarize, summary_markdown,
                                         summary_table)
from ocplan.experiments.executors import EXECUTORS, Crashed, check_executor, run_all

COLUMNS = ("instance", "encoding", "config", "plan_length", "optimal", "instantiate_s", "search_s",
           "total_s", "expanded", "valid", "status", "seed", "operators")
CONFIGS = {
    # name -> (search, heuristic); None, None: a policy of ocplan solve
    "default": (None, None),      # ocplan solve
    "optimal": (None, None),      # ocplan solve --optimal
    "gbfs-hff": ("gbfs", "hff"),
    "astar-blind": ("astar", "blind"),
    "astar-lmcut": ("astar", "lmcut"),
}
LABELS = {"default": "default (lazy_gbfs+hff, the satisficing policy)",
          "optimal": "optimal (the --optimal policy: A*, symmetry, blind then LM-cut)"}
DEFAULT_TIME_LIMIT = 60.0


@dataclass(frozen=True)
class Job:
    """One (instance, encoding) solve; it carries its input, so any worker can run it."""
    instance: int
    seed: int
    encoding: str
    blocks: int
    config: str
    time_limit: float | None
    problem_file: str   # a name, for messages and the plan header
    problem_text: str


@dataclass
class ScalabilityResult:
    rows: list[dict[str, Any]]
    results_csv: Path
    plot: Path | None
    summary_md: Path
    wall_s: float
    summary: dict[str, Any] = field(default_factory=dict)


def config_spec(name: str) -> tuple[str | None, str | None]:
    """(search, heuristic) of a configuration name: one of CONFIGS or 'SEARCH:HEURISTIC'."""
    if name in CONFIGS:
        return CONFIGS[name]
    if ":" in name:
        search, heuristic = name.split(":", 1)
        return search, heuristic
    raise InputError(f"unknown configuration {name!r}: use one of {', '.join(CONFIGS)} or SEARCH:HEURISTIC")


def config_label(name: str) -> str:
    if name in ("default", "optimal"):
        return name
    search, heuristic = config_spec(name)
    return f"{search}+{heuristic}"


# ----------------------------------------------------------------------------- one solve (worker)

_DOMAINS: dict[str, Any] = {}


def _domain(encoding: str):
    if encoding not in _DOMAINS:
        from ocplan.pddl import parse_domain_file

        _DOMAINS[encoding] = parse_domain_file(generate._shipped_domain(encoding))
    return _DOMAINS[encoding]


def run_job(job: Job) -> tuple[dict[str, Any], list[tuple[str, ...]] | None]:
    """Solve and validate one (instance, encoding); returns its row and plan."""
    from ocplan.api import solve
    from ocplan.pddl import parse_problem
    from ocplan.search.result import Status
    from ocplan.validate.symbolic import validate_symbolic

    domain = _domain(job.encoding)
    t0 = time.perf_counter()
    problem = parse_problem(job.problem_text, job.problem_file, domain)
    parse_s = time.perf_counter() - t0
    search, heuristic = config_spec(job.config)
    result = solve(problem, domain, search=search, heuristic=heuristic, optimal=job.config == "optimal",
                   time_limit=job.time_limit)
    stats = result.statistics
    row = _row(job, status=result.status.value, optimal=result.status == Status.SOLVED_OPTIMALLY,
               instantiate_s=round(stats["instantiate_s"], 4), search_s=round(stats["search_s"], 4),
               total_s=round(parse_s + stats["instantiate_s"] + stats["search_s"], 4),
               expanded=stats["expanded"], operators=stats["operators"])
    steps = None
    if result.plan is not None:
        steps = [(s.action, *s.args) for s in result.plan]
        row["plan_length"] = len(steps)
        row["valid"] = bool(validate_symbolic(domain, problem, steps).valid)
    return row, steps


def _row(job: Job, **values: Any) -> dict[str, Any]:
    row = {"instance": job.instance, "encoding": job.encoding, "config": config_label(job.config),
           "plan_length": "", "optimal": False, "instantiate_s": 0.0, "search_s": 0.0, "total_s": 0.0,
           "expanded": 0, "valid": False, "status": "", "seed": job.seed, "operators": 0}
    row.update(values)
    return row


def _plan_text(job: Job, steps: list[tuple[str, ...]]) -> str:
    """The IPC plan file, its header relative to OUT/plans/<encoding>/ (the run's folder can move)."""
    from ocplan.pddl.plans import format_plan

    problems = f"../../problems/{job.encoding}"
    return format_plan(steps, len(steps), True, f"{problems}/domain.pddl",
                       f"{problems}/{Path(job.problem_file).name}")


# ----------------------------------------------------------------------------- the experiment

def _check(instances: int, blocks: int, jobs: int, time_limit: float | None, config: str, executor: str,
           scheduler: str | None) -> None:
    if isinstance(instances, bool) or not isinstance(instances, int) or instances < 1:
        raise InputError(f"--instances must be a positive whole number, got {instances!r}")
    generate.check_arguments(blocks, "both", None)
    check_executor(executor, jobs, scheduler)
    if time_limit is not None and not (isinstance(time_limit, (int, float)) and time_limit > 0):
        raise InputError(f"--time-limit must be a positive number of seconds, got {time_limit!r}")
    search, heuristic = config_spec(config)
    if search is None:
        return
    from ocplan.search.registry import HEURISTICS, SEARCHES

    if search not in SEARCHES:
        raise InputError(f"unknown search {search!r} in configuration {config!r}")
    if heuristic not in HEURISTICS:
        raise InputError(f"unknown heuristic {heuristic!r} in configuration {config!r}")


RUN_FILE = "run.json"        # the parameters of the run, checked by --resume
PARTIAL = "results.partial.csv"


def _prepare(out: Path, instances: int, blocks: int, seed: int, force: bool,
             resume: bool, params: dict[str, Any]) -> tuple[list[tuple[int, int, dict[str, Path]]], list[dict]]:
    """Write every instance's problems (and scene) under OUT/problems/; returns
    them and, with ``resume``, the rows of the interrupted run."""
    if out.exists() and not out.is_dir():
        raise InputError("--out must be a directory, but a file of that name exists", source=str(out))
    done: list[dict] = []
    if resume:
        done = _resumable_rows(out, params)
    elif not force:
        earlier = [out / name for name in ("results.csv", PARTIAL, "summary.md", "time-vs-length.png")]
        earlier += [out / "plans" / enc / f"{generate.instance_name(blocks, seed + i)}.plan"
                    for i in range(instances) for enc in generate.ENCODINGS]
        for path in earlier:
            if path.exists():
                hint = "--resume to finish it, " if path.name == PARTIAL else ""
                raise InputError(f"holds the results of an earlier run; not overwritten "
                                 f"(use {hint}--force or another --out)", source=str(path))
    made = []
    for i in range(instances):
        s = seed + i
        inst = generate.generate_stacking(blocks, s, "both", out / "problems", "observer", force=True)
        made.append((i, s, dict(inst.problem_files)))
    for enc in generate.ENCODINGS:
        (out / "plans" / enc).mkdir(parents=True, exist_ok=True)
    (out / RUN_FILE).write_text(json.dumps(params, indent=1) + "\n")
    return made, done


def _resumable_rows(out: Path, params: dict[str, Any]) -> list[dict]:
    partial = out / PARTIAL
    try:
        earlier = json.loads((out / RUN_FILE).read_text())
    except (OSError, ValueError):
        raise InputError(f"nothing to resume: no {RUN_FILE} of an interrupted run", source=str(out)) from None
    if not partial.is_file():
        raise InputError(f"nothing to resume: no {PARTIAL} (the run finished, or never started)",
                         source=str(out))
    differ = [k for k in ("blocks", "seed", "config", "time_limit") if earlier.get(k) != params[k]]
    if differ:
        raise InputError("--resume with other settings than the interrupted run: "
                         + ", ".join(f"{k} {earlier.get(k)!r} then, {params[k]!r} now" for k in differ),
                         source=str(out))
    with partial.open(newline="") as f:
        rows = [r for r in csv.DictReader(f) if r.get("status")]  # a row cut by the interruption has none
    return [r for r in rows if int(r["instance"]) < params["instances"]]


class Progress:
    """A one-line progress bar on stderr (a line per 10 % when stderr is not a terminal)."""

    def __init__(self, total: int, stream=None, width: int = 30):
        self.total, self.done, self.width = total, 0, width
        self.stream = stream if stream is not None else sys.stderr
        self.tty = getattr(self.stream, "isatty", lambda: False)()
        self.start = time.perf_counter()
        self._last_decile = -1

    def step(self, note: str = "") -> None:
        self.done += 1
        elapsed = time.perf_counter() - self.start
        eta = elapsed / self.done * (self.total - self.done)
        filled = int(self.width * self.done / self.total)
        line = (f"[{'#' * filled}{'.' * (self.width - filled)}] {self.done}/{self.total} solves, "
                f"{elapsed:.0f} s elapsed, ~{eta:.0f} s left {note}")
        if self.tty:
            self.stream.write("\r" + line[:120].ljust(120))
            if self.done == self.total:
                self.stream.write("\n")
        elif self.done * 10 // self.total != self._last_decile:
            self._last_decile = self.done * 10 // self.total
            self.stream.write(line + "\n")
        self.stream.flush()


def run_scalability(instances: int = 500, blocks: int = 4, seed: int = 0, out_dir: str | Path = "scalability",
                    jobs: int = 1, config: str = "default", time_limit: float | None = DEFAULT_TIME_LIMIT,
                    force: bool = False, plot: bool = True,
                    on_progress: Callable[[int, int], None] | None = None,
                    progress_stream=None, executor: str = "local", scheduler: str | None = None,
                    resume: bool = False) -> ScalabilityResult:
    """Run the experiment; returns the rows and the paths written (see module docstring)."""
    _check(instances, blocks, jobs, time_limit, config, executor, scheduler)
    out = Path(out_dir)
    t_start = time.perf_counter()
    params = {"instances": instances, "blocks": blocks, "seed": seed, "config": config, "time_limit": time_limit}
    prepared, rows = _prepare(out, instances, blocks, seed, force, resume, params)
    have = {(int(r["instance"]), r["encoding"]) for r in rows}
    todo = [Job(i, s, enc, blocks, config, time_limit, str(files[enc]), Path(files[enc]).read_text())
            for i, s, files in prepared for enc in generate.ENCODINGS if (i, enc) not in have]
    bar = Progress(max(1, len(todo)), progress_stream)
    # Rows also go to the partial file as they arrive, so an interrupted run keeps them.
    partial_csv = out / PARTIAL
    partial = partial_csv.open("w", newline="")
    partial_writer = csv.DictWriter(partial, fieldnames=COLUMNS)
    partial_writer.writeheader()
    partial_writer.writerows(rows)

    def record(job: Job, result) -> None:
        if isinstance(result, Crashed):
            row, steps = _row(job, status="crashed"), None
        else:
            row, steps = result
        if steps is not None:
            (out / "plans" / job.encoding / f"{generate.instance_name(blocks, job.seed)}.plan").write_text(
                _plan_text(job, steps))
        rows.append(row)
        partial_writer.writerow(row)
        partial.flush()
        bar.step(f"({row['encoding']} #{row['instance']}: {row['plan_length'] or row['status']})")
        if on_progress:
            on_progress(len(rows), len(todo) + len(have))

    try:
        run_all(run_job, todo, record, executor=executor, workers=jobs, scheduler=scheduler)
    finally:
        partial.close()
    rows.sort(key=lambda r: (int(r["instance"]), generate.ENCODINGS.index(r["encoding"])))
    results_csv = out / "results.csv"
    with results_csv.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    partial_csv.unlink()
    wall = time.perf_counter() - t_start
    summary = summarize(rows)
    summary.update(wall_s=round(wall, 1), jobs=jobs, executor=executor, resumed_rows=len(have))
    title = f"{instances} stacking instances, {blocks} blocks, seeds {seed}-{seed + instances - 1}"
    summary_md = out / "summary.md"
    summary_md.write_text(summary_markdown(summary, rows, title, f"{LABELS.get(config, config_label(config))}, "
                                                                 f"time limit {time_limit} s per solve"))
    (out / "summary.json").write_text(json.dumps({**params, **summary}, indent=1) + "\n")
    png = None
    if plot:
        png = out / "time-vs-length.png"
        caption = f"{instances} stacking instances, {blocks} blocks, {config_label(config)}"
        plot_time_vs_length(rows, png, title=caption)
        plot_paired(rows, out / "paired.png", title=caption)
    return ScalabilityResult(rows, results_csv, png, summary_md, wall, summary)


# ----------------------------------------------------------------------------- command

@click.command("scalability")
@click.option("--instances", type=int, default=500, show_default=True, help="Number of random instances.")
@click.option("--blocks", type=int, default=4, show_default=True, help="Blocks per instance.")
@click.option("--seed", type=int, default=0, show_default=True, help="Instance i uses generator seed SEED+i.")
@click.option("--out", "out_dir", required=True, type=click.Path(file_okay=False), help="Output directory.")
@click.option("--jobs", type=int, default=None, help="Local worker processes [default: the number of CPUs].")
@click.option("--config", default="default", show_default=True,
              help=f"Planner configuration: {', '.join(CONFIGS)}, or SEARCH:HEURISTIC.")
@click.option("--time-limit", type=float, default=DEFAULT_TIME_LIMIT, show_default=True,
              help="Seconds per solve.")
@click.option("--executor", type=click.Choice(EXECUTORS), default="local", show_default=True,
              help="local: processes on this machine; dask: a Dask distributed cluster.")
@click.option("--scheduler", default=None,
              help="With --executor dask: the scheduler, tcp://HOST:PORT [default: $DASK_SCHEDULER_ADDRESS].")
@click.option("--resume", is_flag=True, help="Finish an interrupted run in OUT: run only the missing solves.")
@click.option("--force", is_flag=True, help="Replace the results of an earlier run in OUT.")
def scalability_command(instances: int, blocks: int, seed: int, out_dir: str, jobs: int | None, config: str,
                        time_limit: float, executor: str, scheduler: str | None, resume: bool, force: bool) -> None:
    """The paper's scalability experiment: oc against hybrid on random stacking instances.

    Writes OUT/results.csv, OUT/summary.md, OUT/summary.json, the plots
    OUT/time-vs-length.png and OUT/paired.png, and the problems (OUT/problems/)
    and plans (OUT/plans/) it solved.
    """
    if jobs is None:
        jobs = os.cpu_count() or 1
    result = run_scalability(instances, blocks, seed, out_dir, jobs, config, time_limit, force,
                             executor=executor, scheduler=scheduler, resume=resume)
    click.echo(summary_table(result.summary))
    click.echo(f"wrote {result.results_csv}, {result.summary_md}, {result.plot} ({result.wall_s:.0f} s)")
