#!/usr/bin/env python3
"""ocplan's default against LAMA (Fast Downward ``--alias lama-first``) on the
satisficing set (``/work/shared/benchmarks/sat``: 20 IPC domains, 60
problems, most with action costs).

Every run is one subprocess with a wall-time limit (default 30 s, given to
both planners as their own limit; the process group is killed 1 s after it),
timed as a whole process.  Every plan found is checked by ``ocplan validate``
right after its run (its cost is the one the tables use), and with ``--up``
by unified-planning's PlanValidator after all runs (bench/upcheck.py).

    python bench/run_sat.py                                   # both, all 60 problems
    python bench/run_sat.py --domains pegsol-sat11-strips --limit 10
    python bench/run_sat.py --name ocplan-before --configs ocplan   # another label
    python bench/run_sat.py --summary-only                    # re-summarise the CSV

Rows go to ``OUT/results.csv`` (default ``bench/results/sat``), plans to
``OUT/plans/CONFIG/``, the summary to ``--report`` (default
``bench/baseline-sat.md``).  With ``--resume`` the runs already in the CSV are
skipped, so a second ocplan version can be added under another ``--name``
without running LAMA again.  Run it on a quiet core: ``taskset -c 1 python
bench/run_sat.py`` (``--jobs`` > 1 runs problems in parallel: only on an idle
machine).  To measure another checkout of ocplan, put it first on
``PYTHONPATH`` (the planner runs in a temporary directory, so the path wins
over the editable install).
"""
from __future__ import annotations

import argparse
import csv
import datetime as _dt
import json
import shlex
import sys
import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import harness  # noqa: E402
import run_adl  # noqa: E402

SAT_DIR = Path("/work/shared/benchmarks/sat")
LAMA = "lama-first"
# run_adl's columns, and what ocplan's JSON says of its anytime loop: the
# iterations, the one that found the plan, and the first plan's cost and time
# (whole-process start-up + parsing + instantiation + iteration 1).
FIELDS = run_adl.FIELDS + ["iterations", "best_iteration", "first_cost", "first_plan_s"]


# --------------------------------------------------------------------------- problems

def sat_problems(root: Path) -> list[harness.Problem]:
    """``<domain>/pNN.pddl`` with ``pNN-domain.pddl`` (or ``domain_pNN.pddl``,
    ``domain-pNN.pddl``) beside it, else ``<domain>/domain.pddl``."""
    out = []
    for ddir in sorted(p for p in root.iterdir() if p.is_dir()):
        for prob in sorted(ddir.glob("p[0-9]*.pddl")):
            if "domain" in prob.name:
                continue
            for name in (f"{prob.stem}-domain.pddl", f"domain_{prob.stem}.pddl",
                         f"domain-{prob.stem}.pddl", "domain.pddl"):
                if (ddir / name).exists():
                    out.append(harness.Problem(ddir.name, prob.stem, ddir / name, prob))
                    break
    return out


# --------------------------------------------------------------------------- configurations

def lama_config() -> harness.Config:
    """Fast Downward's ``--alias lama-first`` (its first plan, then it stops)."""
    plain = harness.fd_config(LAMA, [], "Fast Downward --alias lama-first")

    def argv(f: harness.RunFiles) -> list[str]:
        return [str(harness.PYTHON), str(harness.FAST_DOWNWARD), "--alias", "lama-first",
                "--overall-time-limit", f"{int(f.time_limit)}s", "--plan-file", str(f.plan),
                str(f.domain), str(f.problem)]

    return harness.Config(LAMA, "fd", plain.description, argv, plain.interpret)


def ocplan_default(name: str) -> harness.Config:
    cfg = harness.ocplan_config(name, None, None,
                                "`ocplan solve --time-limit L` (the default configuration)")
    plain = cfg.interpret

    def interpret(m: harness.Measured, f: harness.RunFiles) -> harness.Outcome:
        out = plain(m, f)
        try:
            data = json.loads(m.stdout.strip().splitlines()[-1])
        except (json.JSONDecodeError, IndexError):
            return out
        st = data.get("statistics") or {}
        its = st.get("iterations")
        if its and out.status == "solved":
            first = its[0]
            startup = max(0.0, m.wall_s - float(st.get("total_s") or 0.0))
            out.extra.update(iterations=len(its),
                             best_iteration=(data.get("config") or {}).get("iteration"),
                             first_cost=first.get("cost"),
                             first_plan_s=round(startup + float(st.get("parse_s") or 0) +
                                                float(st.get("instantiate_s") or 0) +
                                                float(first.get("seconds") or 0), 3))
        return out

    cfg.interpret = interpret
    return cfg


# --------------------------------------------------------------------------- running

def run_one(cfg: harness.Config, prob: harness.Problem, time_limit: float, grace: float,
            env: dict, plans_dir: Path) -> dict:
    """harness.run_one with ocplan validate, plus the anytime columns."""
    extra: dict = {}
    interpret = cfg.interpret

    def keeping(m, f):
        out = interpret(m, f)
        extra.update(out.extra)
        return out

    run = harness.Config(cfg.name, cfg.planner, cfg.description, cfg.argv, keeping)
    row = harness.run_one(run, prob, time_limit, grace, env, plans_dir, run_adl.check_plan)
    if row["status"] == "solved":
        for k in ("iterations", "best_iteration", "first_cost", "first_plan_s"):
            v = extra.get(k)
            row[k] = "" if v is None else v
    return row


def run_all(configs: list[harness.Config], problems: list[harness.Problem], out: Path,
            time_limit: float, grace: float, jobs: int, resume: bool) -> None:
    """Every configuration on every problem, configurations back to back per
    problem; ``jobs`` problems at a time (1: strictly sequential)."""
    import os

    csv_path = out / "results.csv"
    out.mkdir(parents=True, exist_ok=True)
    done = set()
    if resume:
        rows = harness.read_rows(csv_path)
        done = {(r["config"], r["domain"], r["problem"]) for r in rows}
        if rows and list(rows[0]) != FIELDS:  # written with fewer columns: rewrite
            harness.write_rows(csv_path, rows, FIELDS)
    elif csv_path.exists():
        csv_path.unlink()
    new_file = not csv_path.exists()
    env = dict(os.environ)
    lock = threading.Lock()
    todo = [(p, c) for p in problems for c in configs
            if (c.name, p.domain_name, p.name) not in done]
    counter = [0]
    with open(csv_path, "a", newline="") as fcsv:
        writer = csv.DictWriter(fcsv, fieldnames=FIELDS, restval="", extrasaction="ignore")
        if new_file:
            writer.writeheader()

        def one_problem(prob: harness.Problem) -> None:
            for p, cfg in todo:
                if p is not prob:
                    continue
                row = run_one(cfg, prob, time_limit, grace, env, out / "plans")
                with lock:
                    writer.writerow(row)
                    fcsv.flush()
                    counter[0] += 1
                    harness.print_row(counter[0], len(todo), cfg.name, prob.key, row)

        wanted = list(dict.fromkeys(p for p, _ in todo))
        if jobs <= 1:
            for prob in wanted:
                one_problem(prob)
        else:
            with ThreadPoolExecutor(jobs) as pool:
                list(pool.map(one_problem, wanted))


# --------------------------------------------------------------------------- summary

def _cost(r: dict | None) -> float | None:
    return None if r is None or not harness.solved(r) else run_adl._cost(r)


def _num(x: float | None) -> str:
    return "-" if x is None else (f"{int(x)}" if float(x).is_integer() else f"{x:g}")


def _ratio_line(by: dict, num: str, den: str, problems: list[tuple[str, str]]) -> list[str]:
    both = [(d, p) for d, p in problems
            if harness.solved(by.get((num, d, p))) and harness.solved(by.get((den, d, p)))]
    if not both:
        return [f"{num} vs {den}: no problem both solve"]
    med = harness.median
    costs_n = [_cost(by[(num, d, p)]) for d, p in both]
    costs_d = [_cost(by[(den, d, p)]) for d, p in both]
    cost_ratios = sorted(a / b for a, b in zip(costs_n, costs_d)
                         if a is not None and b not in (None, 0))
    walls, _ = harness.wall_ratios(by, num, den, both)
    better = sum(a < b for a, b in zip(costs_n, costs_d) if a is not None and b is not None)
    worse = sum(a > b for a, b in zip(costs_n, costs_d) if a is not None and b is not None)
    def first(r: dict, key: str, fallback: float | None) -> float | None:
        v = r.get(key, "")
        return float(v) if v not in ("", None) else fallback

    first_walls = sorted(first(by[(num, d, p)], "first_plan_s", harness.wall(by[(num, d, p)]))
                         / harness.wall(by[(den, d, p)]) for d, p in both)
    first_costs = sorted(first(by[(num, d, p)], "first_cost", c) / b
                         for (d, p), c, b in zip(both, costs_n, costs_d)
                         if c is not None and b not in (None, 0))
    return [f"{num} vs {den} on the {len(both)} problems both solve: median plan cost "
            f"{_num(med([c for c in costs_n if c is not None]))} vs "
            f"{_num(med([c for c in costs_d if c is not None]))}; median cost ratio "
            f"{med(cost_ratios):.3f} (cheaper on {better}, costlier on {worse}); "
            f"median wall ratio {med(walls):.3f} (min {walls[0]:.3f}, max {walls[-1]:.3f})",
            f"    {num}'s first plan (iteration 1; a run without iterations: its plan): "
            f"median cost ratio {med(first_costs):.3f}, median time ratio "
            f"{med(first_walls):.3f} (start-up + parsing + instantiation + iteration 1, "
            f"against {den}'s wall time)"]


def summarize(rows: list[dict], n_problems: int, header: list[str]) -> str:
    configs = list(dict.fromkeys(r["config"] for r in rows))
    by = {(r["config"], r["domain"], r["problem"]): r for r in rows}
    problems = sorted({(r["domain"], r["problem"]) for r in rows})
    md = list(header)
    head = []
    for c in configs:
        rs = [r for r in rows if r["config"] == c]
        sol = [r for r in rs if harness.solved(r)]
        bad = [r for r in sol if r["valid"] in harness.INVALID]
        head.append(f"{c}: coverage {len(sol)}/{len(rs)}, {len(bad)} invalid plans")
    if LAMA in configs:
        for c in configs:
            if c != LAMA:
                head += _ratio_line(by, c, LAMA, problems)
    md += ["", "## Headline figures", ""] + [f"    - {h.strip()}" if h.startswith(" ")
                                             else f"- {h}" for h in head]
    md += ["", "## Per configuration", ""] + harness.config_table(rows, configs)
    md += ["", "## Coverage per domain", ""] + harness.coverage_table(by, configs, problems)
    md += ["", "## Per problem (cost / wall s; status when unsolved)", "",
           "| problem | " + " | ".join(configs) + " |", "|---|" + "---|" * len(configs)]
    for d, p in problems:
        cells = []
        for c in configs:
            r = by.get((c, d, p))
            if r is None:
                cells.append("-")
            elif harness.solved(r):
                v = _cost(r)
                flag = "" if r["valid"] == "yes" else f" (valid: {r['valid']})"
                cells.append(f"{_num(v)} / {harness.wall(r):.2f}{flag}")
            else:
                cells.append(f"{r['status']} ({harness.wall(r):.1f} s)")
        md.append(f"| {d.replace('-strips', '')}/{p} | " + " | ".join(cells) + " |")
    if len(problems) < n_problems:
        md += ["", f"(partial: {len(problems)} of {n_problems} problems)"]
    return "\n".join(md) + "\n"


# --------------------------------------------------------------------------- main

def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dir", default=str(SAT_DIR), help="benchmark set (default %(default)s)")
    ap.add_argument("--configs", default="ocplan,lama",
                    help="comma-separated: ocplan (its default), lama (lama-first), or any "
                         "bench/harness.py config (default: %(default)s)")
    ap.add_argument("--name", default="ocplan-default",
                    help="the label of ocplan's default in the tables (default %(default)s)")
    ap.add_argument("--domains", help="comma-separated domain names (default: all)")
    ap.add_argument("--problems", help="comma-separated problem names, e.g. p01,p02")
    ap.add_argument("--first", type=int, help="only the first N problems of each domain")
    ap.add_argument("--limit", "--time-limit", dest="time_limit", type=float, default=30.0,
                    help="wall-time limit per run in seconds (default 30)")
    ap.add_argument("--grace", type=float, default=1.0, help="seconds before the hard kill")
    ap.add_argument("--jobs", type=int, default=1, help="problems run at once (default 1)")
    ap.add_argument("--out", default=str(harness.BENCH_DIR / "results" / "sat"))
    ap.add_argument("--report", default=str(harness.BENCH_DIR / "baseline-sat.md"),
                    help="where the summary goes (default %(default)s; '-' for stdout only)")
    ap.add_argument("--resume", action="store_true", help="skip runs already in OUT/results.csv")
    ap.add_argument("--up", action="store_true",
                    help="also check every plan with unified-planning after the runs")
    ap.add_argument("--summary-only", action="store_true")
    args = ap.parse_args(argv)
    harness.exit_on_sigterm()

    all_problems = sat_problems(Path(args.dir))
    out = Path(args.out)
    csv_path = out / "results.csv"
    header_path = out / "header.md"
    if not args.summary_only:
        configs = []
        for spec in (s.strip() for s in args.configs.split(",") if s.strip()):
            try:
                configs.append(ocplan_default(args.name) if spec == "ocplan" else
                               lama_config() if spec == "lama" else harness.resolve_config(spec))
            except ValueError as e:
                print(f"error: {e}", file=sys.stderr)
                return 2
        try:
            problems = harness.select_problems(all_problems, args.domains, args.problems,
                                               args.first)
        except ValueError as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
        for cfg in configs:
            ok, where = cfg.available()
            if not ok:
                print(f"error: {cfg.name}: {where} not found (set OCPLAN_VENV)", file=sys.stderr)
                return 2
        cmd = " ".join(shlex.quote(a) for a in [Path(sys.argv[0]).as_posix()] +
                       (sys.argv[1:] if argv is None else list(argv)))
        started = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
        lines = header_path.read_text().splitlines() if args.resume and header_path.exists() \
            else ["# Satisficing benchmark: ocplan's default against LAMA (lama-first)", ""]
        lines += [f"- run started {started}: `python {cmd}`",
                  f"    - machine: {harness.machine_note()}; ocplan code: "
                  f"{harness.code_version()}",
                  f"    - {len(problems)} of {len(all_problems)} problems of {args.dir}; "
                  f"limit {args.time_limit:g} s per run, whole-process wall time, "
                  f"{args.jobs} job(s); configurations: "
                  + ", ".join(f"`{c.name}` ({c.description})" for c in configs)]
        out.mkdir(parents=True, exist_ok=True)
        header_path.write_text("\n".join(lines) + "\n")
        run_all(configs, problems, out, args.time_limit, args.grace, args.jobs, args.resume)
    rows = harness.read_rows(csv_path)
    if not rows:
        print(f"error: no results in {csv_path}", file=sys.stderr)
        return 2
    if args.up:
        run_adl.up_pass(out, rows, all_problems)
    header = header_path.read_text().splitlines() if header_path.exists() else \
        ["# Satisficing benchmark"]
    header += ["- plan validation: `ocplan validate` after each run (its cost is the one "
               "compared)" + ("; unified-planning's PlanValidator after all runs"
                              if args.up else "")]
    text = summarize(rows, len(all_problems), header)
    harness.write_report([text.rstrip("\n")], None if args.report == "-" else args.report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
