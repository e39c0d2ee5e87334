#!/usr/bin/env python3
"""Landmarks in the satisficing search: lazy GBFS with hFF, with lmcount, and
the alternation of both (``--search lama``), against Fast Downward's
``--alias lama-first``, on the 98 IPC problems and the satisficing set.

Every run is one subprocess with a wall-time limit (default 30 s; the process
group is killed then), timed as a whole process (start-up, parsing and
instantiation included); runs are sequential.  An ocplan run solves with
``solve_task`` on the instantiated task (no plan post-processing) and checks
its plan with the symbolic validator (``ocplan.validate.symbolic``); a Fast
Downward plan is checked with the same validator.  Pin the process to one
core:

    taskset -c 1 /tmp/ov/bin/python bench/landmarks.py --set ipc --time-limit 10 --out bench/results/landmarks/ipc.csv
    taskset -c 1 /tmp/ov/bin/python bench/landmarks.py --set sat --configs lama --out bench/results/landmarks/sat-lama.csv
    /tmp/ov/bin/python bench/landmarks.py --summary bench/results/landmarks/ipc.csv
    /tmp/ov/bin/python bench/landmarks.py --summary bench/results/landmarks/sat-*.csv \
        bench/results/sat/results.csv --configs hff,lama,lama-first,ocplan-before

``--configs`` picks among hff, lmcount, lama, lama-first (Fast Downward).
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SETS = {"ipc": REPO / "tests" / "data" / "ipc", "sat": REPO.parent / "shared" / "benchmarks" / "sat"}
FAST_DOWNWARD = Path(sys.executable).parent.parent / "lib" / "python3.11" / "site-packages" / \
    "up_fast_downward" / "downward" / "fast-downward.py"
CONFIGS = {"hff": ("lazy_gbfs", "hff"), "lmcount": ("lazy_gbfs", "lmcount"),
           "lama": ("lama", None), "lama-first": None}
FIELDS = ["config", "domain", "problem", "status", "wall_s", "plan_length", "cost", "valid",
          "expanded", "landmarks", "note"]


def problems(root: Path) -> list[tuple[str, str, Path, Path]]:
    """(domain, problem, domain file, problem file) from the set's manifest."""
    out = []
    with open(root / "manifest.csv") as f:
        for row in csv.DictReader(f):
            name = row.get("problem") or Path(row["file"]).stem
            if "domain" in name:
                continue
            d = root / row["domain"]
            prob = d / f"{name}.pddl"
            dom = d / f"{name}-domain.pddl"
            if not dom.exists():
                dom = d / "domain.pddl"
            out.append((row["domain"], name, dom, prob))
    return out


# --------------------------------------------------------------------------- worker

def worker(search: str, heuristic: str | None, domain: str, problem: str, limit: float) -> None:
    """Solve one problem in this process and print one JSON line."""
    sys.path.insert(0, str(REPO))
    from ocplan.api import instantiate
    from ocplan.pddl import parse_domain_file, parse_problem_file
    from ocplan.search.registry import solve_task
    from ocplan.validate.symbolic import validate_symbolic

    start = time.perf_counter()
    dom = parse_domain_file(domain)
    prob = parse_problem_file(problem, dom)
    task = instantiate(dom, prob)
    left = max(0.0, limit - (time.perf_counter() - start))
    r = solve_task(task, search, heuristic, time_limit=left)
    out = {"status": r.status.value, "expanded": r.stats.expanded,
           "landmarks": r.stats.extra.get("landmarks", "")}
    if r.plan is not None:
        v = validate_symbolic(dom, prob, r.plan.steps)
        out.update(plan_length=len(r.plan), cost=r.plan.cost, valid="yes" if v.valid else "no")
    print(json.dumps(out), flush=True)


def run_ocplan(cfg: str, dom: Path, prob: Path, limit: float) -> dict:
    search, heuristic = CONFIGS[cfg]
    argv = [sys.executable, __file__, "--worker", search, heuristic or "-", str(dom), str(prob),
            str(limit)]
    row, out, _ = _measured(argv, limit + 2)
    if out is None:
        return row
    for line in reversed(out.splitlines()):
        if line.startswith("{"):
            row.update(json.loads(line))
            break
    else:
        row.update(status="error", note=out[-200:])
    return row


def run_fd(dom: Path, prob: Path, limit: float) -> dict:
    from ocplan.pddl import parse_domain_file, parse_problem_file
    from ocplan.pddl.plans import parse_plan
    from ocplan.validate.symbolic import validate_symbolic

    with tempfile.TemporaryDirectory() as tmp:
        plan = Path(tmp) / "plan"
        argv = [sys.executable, str(FAST_DOWNWARD), "--overall-time-limit", f"{int(limit)}s",
                "--alias", "lama-first", "--plan-file", str(plan), str(dom), str(prob)]
        row, out, code = _measured(argv, limit + 2, cwd=tmp)
        if out is None:
            return row
        exp = [ln for ln in out.splitlines() if ln.startswith("[t=") and "Expanded " in ln]
        if exp:
            row["expanded"] = int(exp[-1].split("Expanded ")[1].split()[0])
        if code == 0 and plan.exists():
            d = parse_domain_file(dom)
            p = parse_problem_file(prob, d)
            steps = parse_plan(plan.read_text()).steps
            v = validate_symbolic(d, p, steps)
            row.update(status="solved", plan_length=len(steps), cost=v.cost,
                       valid="yes" if v.valid else "no")
        else:
            row["status"] = {12: "unsolved", 21: "timeout", 23: "timeout", 22: "memout"}.get(
                code, f"exit {code}")
    return row


def _measured(argv: list[str], hard: float, cwd: str | None = None):
    """(row with wall_s, stdout or None when killed, return code)."""
    start = time.perf_counter()
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            cwd=cwd, start_new_session=True)
    try:
        out, _ = proc.communicate(timeout=hard)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        return {"status": "timeout", "wall_s": round(time.perf_counter() - start, 2)}, None, None
    return {"wall_s": round(time.perf_counter() - start, 2)}, out, proc.returncode


# --------------------------------------------------------------------------- summary

def summary(paths: list[Path], only: set[str] | None = None) -> str:
    """One table over the rows of all ``paths`` (this script's CSVs, or
    bench/run_sat.py's, whose ``expansions`` column is read as ``expanded``),
    restricted to the configs in ``only``."""
    rows = []
    for path in paths:
        with open(path) as f:
            for r in csv.DictReader(f):
                r.setdefault("expanded", r.get("expansions", ""))
                if only is None or r["config"] in only:
                    rows.append(r)
    lines = []
    configs = list(dict.fromkeys(r["config"] for r in rows))
    keys = list(dict.fromkeys((r["domain"], r["problem"]) for r in rows))
    by = {(r["config"], r["domain"], r["problem"]): r for r in rows}
    ok = {c: {k for k in keys if _solved(by.get((c, *k)))} for c in configs}
    both = set.intersection(*ok.values()) if ok else set()
    lines += [f"{len(keys)} problems: " + ", ".join(p.name for p in paths), "",
              "| config | solved | invalid | median wall s (all solved) | "
              f"median wall s (the {len(both)} solved by all) | sum of cost (those) | "
              "median expanded (those) |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for c in configs:
        mine = [by[(c, *k)] for k in keys if (c, *k) in by]
        solved = [r for r in mine if _solved(r)]
        common = [by[(c, *k)] for k in sorted(both)]
        invalid = sum(1 for r in mine if r.get("valid") == "no")
        exp = [int(r["expanded"]) for r in common if r.get("expanded")]
        lines.append(f"| {c} | {len(solved)} | {invalid} | "
                     f"{_median([float(r['wall_s']) for r in solved])} | "
                     f"{_median([float(r['wall_s']) for r in common])} | "
                     f"{sum(float(r['cost']) for r in common):.0f} | "
                     f"{statistics.median(exp) if exp else '-'} |")
    lines.append("")
    domains = list(dict.fromkeys(k[0] for k in keys))
    lines += ["| domain | " + " | ".join(configs) + " |",
              "| --- | " + " | ".join("---" for _ in configs) + " |"]
    for d in domains:
        n = sum(1 for k in keys if k[0] == d)
        lines.append(f"| {d} ({n}) | " + " | ".join(
            str(sum(1 for k in ok[c] if k[0] == d)) for c in configs) + " |")
    lines.append("")
    return "\n".join(lines)


def _solved(r: dict | None) -> bool:
    return r is not None and r["status"].startswith("solved") and r.get("valid") == "yes"


def _median(xs: list[float]) -> str:
    return f"{statistics.median(xs):.2f}" if xs else "-"


# --------------------------------------------------------------------------- main

def main() -> None:
    if len(sys.argv) > 1 and sys.argv[1] == "--worker":
        _, _, search, heuristic, dom, prob, limit = sys.argv
        worker(search, None if heuristic == "-" else heuristic, dom, prob, float(limit))
        return
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--set", choices=sorted(SETS), default="ipc")
    ap.add_argument("--configs", default="hff,lmcount,lama,lama-first")
    ap.add_argument("--domains", default=None, help="comma-separated domain names")
    ap.add_argument("--time-limit", type=float, default=30.0)
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--summary", type=Path, nargs="*", default=None,
                    help="print one table over these CSVs (with --configs: only those)")
    args = ap.parse_args()
    if args.summary is not None:
        only = set(args.configs.split(",")) if "--configs" in sys.argv else None
        print(summary(args.summary, only))
        return
    sys.path.insert(0, str(REPO))
    configs = args.configs.split(",")
    out = args.out or REPO / "bench" / "results" / f"landmarks-{args.set}.csv"
    todo = problems(SETS[args.set])
    if args.domains:
        keep = set(args.domains.split(","))
        todo = [p for p in todo if p[0] in keep]
    with open(out, "w", newline="") as f:
        w = csv.DictWriter(f, FIELDS, extrasaction="ignore")
        w.writeheader()
        for domain, name, dom, prob in todo:
            for cfg in configs:
                row = run_fd(dom, prob, args.time_limit) if cfg == "lama-first" else \
                    run_ocplan(cfg, dom, prob, args.time_limit)
                row.update(config=cfg, domain=domain, problem=name)
                w.writerow(row)
                f.flush()
                print(f"{domain}/{name} {cfg}: {row.get('status')} {row.get('wall_s')} s "
                      f"len {row.get('plan_length', '-')} valid {row.get('valid', '-')}",
                      flush=True)


if __name__ == "__main__":
    main()
