"""The default `ocplan solve` against Fast Downward's lazy greedy search with
hFF and preferred operators, on the paper's 16-step problems (oc and hybrid).

Issue 3's target (oc encoding): ocplan's whole-process wall time at most 0.25x
Fast Downward's, with a plan of at most 18 steps.  Every run is a whole
process (start-up, parsing, instantiation, search, post-processing), timed by
wall clock and by the child's user CPU (the machine is shared; user CPU shows
what the wall time hides).  Runs are interleaved (ocplan, FD, ocplan, FD, ...)
so both see the same load; the table holds medians and their ratios.

    /work/venv/bin/python bench/paper16_default.py [--runs 3] [--out FILE.md]
        [-- EXTRA OCPLAN ARGS, e.g. --search gbfs --heuristic hadd]
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from harness import fast_downward_script, fd_log_figures, timed, write_report  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
PYTHON = sys.executable
PROBLEMS = ("domains/oc/paper-16.pddl", "domains/hybrid/paper-16.pddl")
FD_ARGS = ["--evaluator", "h=ff()", "--search", "lazy_greedy([h],preferred=[h])"]


def run_fast_downward(problem: str) -> dict:
    domain = str(Path(problem).parent / "domain.pddl")
    with tempfile.TemporaryDirectory() as tmp:  # FD writes output.sas and sas_plan here
        wall, user, proc = timed([PYTHON, str(fast_downward_script()), str(ROOT / domain),
                                  str(ROOT / problem), *FD_ARGS], tmp)
    steps = fd_log_figures(proc.stdout)["length"]
    return {"wall": wall, "user": user, "steps": steps,
            **({} if steps is not None else {"error": (proc.stderr or proc.stdout)[-300:]})}


def run_ocplan(problem: str, extra: list[str]) -> dict:
    cmd = [PYTHON, "-m", "ocplan", "solve", problem, "--json", *extra]
    wall, user, proc = timed(cmd, str(ROOT))
    try:
        data = json.loads(proc.stdout)
    except json.JSONDecodeError:
        return {"wall": wall, "user": user, "steps": None,
                "error": (proc.stderr or proc.stdout)[-300:]}
    plan = data.get("plan")
    stats = data.get("statistics", {})
    return {"wall": wall, "user": user, "steps": None if plan is None else len(plan),
            "raw_steps": stats.get("plan_length_before_elimination"),
            "expanded": stats.get("expanded"), "config": data.get("config")}


def median(rows: list[dict], key: str):
    values = [r[key] for r in rows if r.get(key) is not None]
    return statistics.median(values) if values else None


def fmt(x, spec: str = ".2f") -> str:
    return "-" if x is None else format(x, spec)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--out", default=None, help="also write the Markdown table here")
    ap.add_argument("extra", nargs="*", help="extra `ocplan solve` arguments (after --)")
    args = ap.parse_args()
    lines = [f"# default `ocplan solve` vs Fast Downward lazy_greedy(ff, preferred), "
             f"medians of {args.runs} interleaved runs", "",
             f"load average at start: {os.getloadavg()[0]:.2f}; ocplan extra args: "
             f"{' '.join(args.extra) or '(none)'}", "",
             "| problem | planner | wall s | user s | steps | notes |", "|---|---|---|---|---|---|"]
    verdicts = []
    for problem in PROBLEMS:
        ours, fd = [], []
        for _ in range(args.runs):
            ours.append(run_ocplan(problem, args.extra))
            fd.append(run_fast_downward(problem))
        o, f = ours[-1], fd[-1]
        lines.append(f"| {problem} | ocplan | {fmt(median(ours, 'wall'))} | "
                     f"{fmt(median(ours, 'user'))} | {o['steps']} | search plan "
                     f"{o.get('raw_steps')} steps, {o.get('expanded')} expanded, "
                     f"{o.get('config')} {o.get('error', '')} |")
        lines.append(f"| {problem} | fast-downward | {fmt(median(fd, 'wall'))} | "
                     f"{fmt(median(fd, 'user'))} | {f['steps']} | {f.get('error', '')} |")
        mw, fw = median(ours, "wall"), median(fd, "wall")
        mu, fu = median(ours, "user"), median(fd, "user")
        rw = mw / fw if mw and fw else None
        ru = mu / fu if mu and fu else None
        lines.append(f"| {problem} | ratio ocplan/FD | {fmt(rw)} | {fmt(ru)} | | |")
        if problem.startswith("domains/oc/"):
            ok = rw is not None and rw <= 0.25 and o["steps"] is not None and o["steps"] <= 18
            verdicts.append(f"oc target (wall ratio <= 0.25 and <= 18 steps): "
                            f"{'met' if ok else 'NOT met'} (ratio {fmt(rw)}, "
                            f"{o['steps']} steps)")
    lines += [""] + verdicts
    write_report(lines, args.out)


if __name__ == "__main__":
    main()
