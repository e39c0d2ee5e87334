"""The paper's scalability experiment: random stacking instances, oc against hybrid.

Each instance is a random scene of the stacking generator (``ocplan.generate``,
seed = base seed + instance number, the four observer orientations so that both
encodings describe the same scene); it is solved in both encodings with one
planner configuration, every plan is checked by the symbolic validator (which
shares no code with instantiation), and the figures go to ``results.csv`` and
the paper-like plot ``time-vs-length.png`` (computation time per plan length,
log scale).  The problems and plans are written too, so that any row can be
re-run or replayed in PyBullet (``ocplan validate --physics``).

Workers are separate processes (``--jobs``); each reports one (instance,
encoding) row, so the results do not depend on the number of jobs, only the
timings do.  Rows are appended to ``results.partial.csv`` as they arrive (an
interrupted run keeps them); ``results.csv`` is written, sorted, at the end.
"""
from __future__ import annotations

import csv
import math
import os
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import click

from ocplan import generate
from ocplan.errors import InputError

COLUMNS = ("instance", "encoding", "config", "plan_length", "optimal", "instantiate_s", "search_s",
           "total_s", "expanded", "valid", "status", "seed", "operators")
CONFIGS = {
    # name -> (search, heuristic); "default" is ocplan solve's default configuration
    "default": ("lazy_gbfs", "hff"),
    "gbfs-hff": ("gbfs", "hff"),
    "astar-blind": ("astar", "blind"),
    "astar-lmcut": ("astar", "lmcut"),
}
DEFAULT_TIME_LIMIT = 60.0


@dataclass(frozen=True)
class Job:
    instance: int
    seed: int
    encoding: str
    blocks: int
    config: str
    time_limit: float | None
    problem_file: str
    plan_file: str


@dataclass
class ScalabilityResult:
    rows: list[dict[str, Any]]
    results_csv: Path
    plot: Path | None
    summary_md: Path
    wall_s: float
    summary: dict[str, Any] = field(default_factory=dict)


def config_spec(name: str) -> tuple[str, str]:
    """(search, heuristic) of a configuration name: one of CONFIGS or 'SEARCH:HEURISTIC'."""
    if name in CONFIGS:
        return CONFIGS[name]
    if ":" in name:
        search, heuristic = name.split(":", 1)
        return search, heuristic
    raise InputError(f"unknown configuration {name!r}: use one of {', '.join(CONFIGS)} or SEARCH:HEURISTIC")


def config_label(name: str) -> str:
    search, heuristic = config_spec(name)
    return f"{search}+{heuristic}"


# ----------------------------------------------------------------------------- one solve (worker)

_DOMAINS: dict[str, Any] = {}


def _domain(encoding: str):
    if encoding not in _DOMAINS:
        from ocplan.pddl import parse_domain_file

        _DOMAINS[encoding] = parse_domain_file(generate._shipped_domain(encoding))
    return _DOMAINS[encoding]


def run_job(job: Job) -> dict[str, Any]:
    """Solve and validate one (instance, encoding); returns its results row."""
    from ocplan.api import solve
    from ocplan.pddl import parse_problem
    from ocplan.search.result import Status
    from ocplan.validate.symbolic import validate_symbolic

    domain = _domain(job.encoding)
    text = Path(job.problem_file).read_text()
    t0 = time.perf_counter()
    problem = parse_problem(text, job.problem_file, domain)
    parse_s = time.perf_counter() - t0
    search, heuristic = config_spec(job.config)
    result = solve(problem, domain, search=search, heuristic=heuristic, time_limit=job.time_limit)
    stats = result.statistics
    row: dict[str, Any] = {
        "instance": job.instance, "encoding": job.encoding, "config": config_label(job.config),
        "plan_length": "", "optimal": result.status == Status.SOLVED_OPTIMALLY,
        "instantiate_s": round(stats["instantiate_s"], 4), "search_s": round(stats["search_s"], 4),
        "total_s": round(parse_s + stats["instantiate_s"] + stats["search_s"], 4),
        "expanded": stats["expanded"], "valid": False, "status": result.status.value,
        "seed": job.seed, "operators": stats["operators"],
    }
    if result.plan is not None:
        steps = [(s.action, *s.args) for s in result.plan]
        row["plan_length"] = len(steps)
        row["valid"] = bool(validate_symbolic(domain, problem, steps).valid)
        Path(job.plan_file).write_text(
            f"; domain: ../../problems/{job.encoding}/domain.pddl\n"
            f"; problem: ../../problems/{job.encoding}/{Path(job.problem_file).name}\n"
            + "".join(f"({' '.join(s)})\n" for s in steps)
            + f"; cost = {len(steps)} (unit cost)\n")
    return row


# ----------------------------------------------------------------------------- the experiment

def _check(instances: int, blocks: int, jobs: int, time_limit: float | None, config: str) -> None:
    if isinstance(instances, bool) or not isinstance(instances, int) or instances < 1:
        raise InputError(f"--instances must be a positive whole number, got {instances!r}")
    generate.check_arguments(blocks, "both", None)
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise InputError(f"--jobs must be a positive whole number, got {jobs!r}")
    if time_limit is not None and not (isinstance(time_limit, (int, float)) and time_limit > 0):
        raise InputError(f"--time-limit must be a positive number of seconds, got {time_limit!r}")
    search, heuristic = config_spec(config)
    from ocplan.search.registry import HEURISTICS, SEARCHES

    if search not in SEARCHES:
        raise InputError(f"unknown search {search!r} in configuration {config!r}")
    if heuristic not in HEURISTICS:
        raise InputError(f"unknown heuristic {heuristic!r} in configuration {config!r}")


def _prepare(out: Path, instances: int, blocks: int, seed: int, force: bool) -> list[tuple[int, int, dict[str, Path]]]:
    """Write every instance's problems (and scene) under OUT/problems/."""
    if out.exists() and not out.is_dir():
        raise InputError("--out must be a directory, but a file of that name exists", source=str(out))
    if not force:
        earlier = [out / name for name in ("results.csv", "results.partial.csv", "summary.md", "time-vs-length.png")]
        earlier += [out / "plans" / enc / f"{generate.instance_name(blocks, seed + i)}.plan"
                    for i in range(instances) for enc in generate.ENCODINGS]
        for path in earlier:
            if path.exists():
                raise InputError("holds the results of an earlier run; not overwritten "
                                 "(use --force or another --out)", source=str(path))
    made = []
    for i in range(instances):
        s = seed + i
        inst = generate.generate_stacking(blocks, s, "both", out / "problems", "observer", force=force)
        made.append((i, s, dict(inst.problem_files)))
    for enc in generate.ENCODINGS:
        (out / "plans" / enc).mkdir(parents=True, exist_ok=True)
    return made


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
                    progress_stream=None) -> ScalabilityResult:
    """Run the experiment; returns the rows and the paths written (see module docstring)."""
    _check(instances, blocks, jobs, time_limit, config)
    out = Path(out_dir)
    t_start = time.perf_counter()
    prepared = _prepare(out, instances, blocks, seed, force)
    todo = [Job(i, s, enc, blocks, config, time_limit, str(files[enc]),
                str(out / "plans" / enc / f"{generate.instance_name(blocks, s)}.plan"))
            for i, s, files in prepared for enc in generate.ENCODINGS]
    bar = Progress(len(todo), progress_stream)
    rows: list[dict[str, Any]] = []
    # Rows also go to a partial file as they arrive, so an interrupted run keeps them.
    partial_csv = out / "results.partial.csv"
    partial = partial_csv.open("w", newline="")
    partial_writer = csv.DictWriter(partial, fieldnames=COLUMNS)
    partial_writer.writeheader()

    def record(row: dict[str, Any]) -> None:
        rows.append(row)
        partial_writer.writerow(row)
        partial.flush()
        bar.step(f"({row['encoding']} #{row['instance']}: {row['plan_length'] or row['status']})")
        if on_progress:
            on_progress(len(rows), len(todo))

    try:
        if jobs == 1:
            for job in todo:
                record(run_job(job))
        else:
            import multiprocessing

            # spawn: workers start clean (no inherited state), the same on every platform
            pool = ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"))
            try:
                futures = [pool.submit(run_job, job) for job in todo]
                for future in as_completed(futures):
                    record(future.result())
            finally:
                pool.shutdown(wait=True, cancel_futures=True)
    finally:
        partial.close()
    rows.sort(key=lambda r: (r["instance"], generate.ENCODINGS.index(r["encoding"])))
    results_csv = out / "results.csv"
    with results_csv.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    partial_csv.unlink()
    wall = time.perf_counter() - t_start
    summary = summarize(rows)
    summary["wall_s"] = round(wall, 1)
    summary["jobs"] = jobs
    summary_md = out / "summary.md"
    summary_md.write_text(summary_markdown(summary, rows, instances, blocks, seed, config, time_limit))
    png = None
    if plot:
        png = out / "time-vs-length.png"
        plot_time_vs_length(rows, png, title=f"{instances} stacking instances, {blocks} blocks, "
                                             f"{config_label(config)}")
    return ScalabilityResult(rows, results_csv, png, summary_md, wall, summary)


# ----------------------------------------------------------------------------- figures

def _median(values: Sequence[float]) -> float:
    return statistics.median(values) if values else math.nan


def summarize(rows: Iterable[dict[str, Any]]) -> dict[str, Any]:
    """Per encoding: solved, valid, median/mean times; per instance: oc against hybrid."""
    rows = list(rows)
    out: dict[str, Any] = {"encodings": {}}
    for enc in generate.ENCODINGS:
        mine = [r for r in rows if r["encoding"] == enc]
        solved = [r for r in mine if r["plan_length"] != ""]
        times = [float(r["total_s"]) for r in solved]
        out["encodings"][enc] = {
            "instances": len(mine), "solved": len(solved),
            "valid": sum(r["valid"] in (True, "True") for r in solved),   # rows from a CSV hold strings
            "median_total_s": round(_median(times), 4),
            "mean_total_s": round(statistics.fmean(times), 4) if times else math.nan,
            "max_total_s": round(max(times), 4) if times else math.nan,
            "median_plan_length": _median([int(r["plan_length"]) for r in solved]),
            "median_expanded": _median([int(r["expanded"]) for r in solved]),
            "median_instantiate_s": round(_median([float(r["instantiate_s"]) for r in solved]), 4),
            "median_search_s": round(_median([float(r["search_s"]) for r in solved]), 4),
            "operators": _median([int(r["operators"]) for r in mine]),
        }
    by_instance: dict[int, dict[str, dict]] = {}
    for r in rows:
        by_instance.setdefault(int(r["instance"]), {})[r["encoding"]] = r
    pairs = [(p["oc"], p["hybrid"]) for p in by_instance.values()
             if "oc" in p and "hybrid" in p and p["oc"]["plan_length"] != "" and p["hybrid"]["plan_length"] != ""]
    if pairs:
        ratios = [float(o["total_s"]) / max(float(h["total_s"]), 1e-9) for o, h in pairs]
        out["paired"] = {
            "instances": len(pairs),
            "oc_faster": sum(float(o["total_s"]) < float(h["total_s"]) for o, h in pairs),
            "median_time_ratio_oc_over_hybrid": round(_median(ratios), 3),
            "oc_shorter_plan": sum(int(o["plan_length"]) < int(h["plan_length"]) for o, h in pairs),
            "hybrid_shorter_plan": sum(int(o["plan_length"]) > int(h["plan_length"]) for o, h in pairs),
        }
    return out


def per_length(rows: Iterable[dict[str, Any]]) -> dict[str, dict[int, list[float]]]:
    table: dict[str, dict[int, list[float]]] = {enc: {} for enc in generate.ENCODINGS}
    for r in rows:
        if r["plan_length"] != "":
            table[r["encoding"]].setdefault(int(r["plan_length"]), []).append(float(r["total_s"]))
    return table


def summary_markdown(summary: dict[str, Any], rows, instances, blocks, seed, config, time_limit) -> str:
    lines = [f"# Scalability: {instances} stacking instances, {blocks} blocks, seeds {seed}-{seed + instances - 1}",
             "", f"Configuration: {config_label(config)} (time limit {time_limit} s per solve); "
                 f"wall time {summary.get('wall_s')} s with {summary.get('jobs')} job(s).", "",
             "| encoding | solved | valid | operators | median plan length | median expanded "
             "| median instantiate s | median search s | median total s | mean total s | max total s |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for enc, s in summary["encodings"].items():
        lines.append(f"| {enc} | {s['solved']}/{s['instances']} | {s['valid']} | {s['operators']} "
                     f"| {s['median_plan_length']} | {s['median_expanded']} | {s['median_instantiate_s']} "
                     f"| {s['median_search_s']} | {s['median_total_s']} | {s['mean_total_s']} | {s['max_total_s']} |")
    if "paired" in summary:
        p = summary["paired"]
        lines += ["", f"Paired over {p['instances']} instances solved in both: oc faster on {p['oc_faster']}, "
                      f"median time ratio oc/hybrid {p['median_time_ratio_oc_over_hybrid']}; "
                      f"oc plan shorter on {p['oc_shorter_plan']}, hybrid plan shorter on {p['hybrid_shorter_plan']}."]
    table = per_length(rows)
    lengths = sorted(set(table["oc"]) | set(table["hybrid"]))
    lines += ["", "Median total time (s) per plan length (count):", "",
              "| plan length | oc | hybrid |", "|---|---|---|"]
    for n in lengths:
        cells = []
        for enc in generate.ENCODINGS:
            v = table[enc].get(n, [])
            cells.append(f"{_median(v):.3f} ({len(v)})" if v else "-")
        lines.append(f"| {n} | {cells[0]} | {cells[1]} |")
    return "\n".join(lines) + "\n"


def plot_time_vs_length(rows: Iterable[dict[str, Any]], path: Path, title: str = "") -> None:
    """The paper's figure: time (log scale) against plan length, oc blue circles, hybrid red crosses."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    table = per_length(rows)
    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=120)
    styles = {"oc": dict(color="tab:blue", marker="o", mfc="none", label="object-centered (oc)"),
              "hybrid": dict(color="tab:red", marker="x", label="hybrid observer-object")}
    offsets = {"oc": -0.15, "hybrid": 0.15}
    for enc in generate.ENCODINGS:
        xs, ys = [], []
        for n, times in sorted(table[enc].items()):
            xs += [n + offsets[enc]] * len(times)
            ys += times
        style = dict(styles[enc])
        label = style.pop("label")
        ax.plot(xs, ys, linestyle="none", markersize=5, alpha=0.5, label=label, **style)
        med = sorted(table[enc].items())
        ax.plot([n + offsets[enc] for n, _ in med], [_median(t) for _, t in med], color=style["color"],
                linewidth=1.2, alpha=0.8, label="median per length")
    ax.set_yscale("log")
    ax.set_xlabel("plan length (steps)")
    ax.set_ylabel("computation time (s)")
    if title:
        ax.set_title(title, fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


# ----------------------------------------------------------------------------- command

@click.command("scalability")
@click.option("--instances", type=int, default=500, show_default=True, help="Number of random instances.")
@click.option("--blocks", type=int, default=4, show_default=True, help="Blocks per instance.")
@click.option("--seed", type=int, default=0, show_default=True, help="Instance i uses generator seed SEED+i.")
@click.option("--out", "out_dir", required=True, type=click.Path(file_okay=False), help="Output directory.")
@click.option("--jobs", type=int, default=None, help="Worker processes [default: the number of CPUs].")
@click.option("--config", default="default", show_default=True,
              help=f"Planner configuration: {', '.join(CONFIGS)}, or SEARCH:HEURISTIC.")
@click.option("--time-limit", type=float, default=DEFAULT_TIME_LIMIT, show_default=True,
              help="Seconds per solve.")
@click.option("--force", is_flag=True, help="Replace the results of an earlier run in OUT.")
def scalability_command(instances: int, blocks: int, seed: int, out_dir: str, jobs: int | None, config: str,
                        time_limit: float, force: bool) -> None:
    """The paper's scalability experiment: oc against hybrid on random stacking instances.

    Writes OUT/results.csv, OUT/time-vs-length.png, OUT/summary.md, and the
    problems (OUT/problems/) and plans (OUT/plans/) it solved.
    """
    result = run_scalability(instances, blocks, seed, out_dir, jobs or os.cpu_count() or 1, config,
                             time_limit, force)
    for enc, s in result.summary["encodings"].items():
        click.echo(f"{enc}: solved {s['solved']}/{s['instances']}, valid {s['valid']}, "
                   f"median plan length {s['median_plan_length']}, median time {s['median_total_s']} s, "
                   f"mean {s['mean_total_s']} s")
    if "paired" in result.summary:
        p = result.summary["paired"]
        click.echo(f"oc faster on {p['oc_faster']}/{p['instances']} instances, "
                   f"median time ratio oc/hybrid {p['median_time_ratio_oc_over_hybrid']}")
    click.echo(f"wrote {result.results_csv}, {result.plot}, {result.summary_md} ({result.wall_s:.0f} s)")
