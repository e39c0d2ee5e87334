"""Optimal planning on the paper's 16-step problems: ocplan --optimal against
Fast Downward's fastest optimal configuration, A* with the blind heuristic.

Every run is a whole process (start-up, parsing, instantiation, search), timed
by wall clock and by the child's user CPU (the machine is shared: the user CPU
shows what the wall time hides).  Medians over ``--runs`` runs; the ratio is
ocplan's median wall time over Fast Downward's, measured in the same session.

    /work/venv/bin/python bench/optimal_paper16.py [--runs 3] [--heuristic blind]
        [--out bench/results/optimal_paper16.md]

It runs ``ocplan solve --optimal`` (symmetric instantiation, then orbit A*
with LM-cut, or the goal bound first where LM-cut is costly, as on paper-16).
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


def run_fast_downward(problem: str) -> dict:
    domain = str(Path(problem).parent / "domain.pddl")
    with tempfile.TemporaryDirectory() as tmp:
        wall, user, proc = timed([PYTHON, str(fast_downward_script()), str(ROOT / domain),
                                  str(ROOT / problem), "--search", "astar(blind())"], tmp)
    out = proc.stdout
    fig = fd_log_figures(out)
    solved = fig["length"] is not None
    return {"wall": wall, "user": user, "plan_length": fig["length"],
            "expanded": fig["expanded"], "optimal": solved,
            **({} if solved else {"error": (proc.stderr or out)[-500:]})}


def run_ocplan(problem: str, heuristic: str | None) -> dict:
    cmd = [PYTHON, "-m", "ocplan", "solve", problem, "--optimal", "--json"]
    if heuristic:
        cmd += ["--heuristic", heuristic]
    wall, user, proc = timed(cmd, str(ROOT))
    try:
        data = json.loads(proc.stdout)
    except json.JSONDecodeError:
        return {"wall": wall, "user": user, "plan_length": None, "expanded": None,
                "optimal": False, "error": (proc.stderr or proc.stdout)[-500:]}
    plan = data.get("plan")
    stats = data.get("statistics", {})
    return {"wall": wall, "user": user, "plan_length": None if plan is None else len(plan),
            "expanded": stats.get("expanded"), "optimal": data.get("optimal"),
            "config": data.get("config"), "symmetry_group": stats.get("symmetry_group")}


def median(rows: list[dict], key: str):
    values = [r[key] for r in rows if r.get(key) is not None]
    return statistics.median(values) if values else None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--heuristic", default=None, help="heuristic for ocplan (default: its own)")
    ap.add_argument("--out", default=None, help="also write the Markdown table here")
    args = ap.parse_args()
    lines = [f"# ocplan --optimal vs Fast Downward astar(blind()), medians of {args.runs} runs",
             "", f"load average at start: {os.getloadavg()[0]:.2f}",
             "", "| problem | planner | wall s | user s | expanded | plan | optimal |",
             "|---|---|---|---|---|---|---|"]
    ratios = []
    for problem in PROBLEMS:
        ours, fd = [], []
        for _ in range(args.runs):  # interleaved, so both see the same machine load
            ours.append(run_ocplan(problem, args.heuristic))
            fd.append(run_fast_downward(problem))
        for name, rows in (("ocplan", ours), ("fast-downward", fd)):
            last = rows[-1]
            lines.append(f"| {problem} | {name} | {median(rows, 'wall'):.2f} | "
                         f"{median(rows, 'user'):.2f} | {median(rows, 'expanded')} | "
                         f"{last['plan_length']} | {last['optimal']} |")
            if last.get("error"):
                lines.append(f"| | error | {last['error']!r} | | | | |")
        ratio = median(ours, "wall") / median(fd, "wall")
        ratio_user = median(ours, "user") / median(fd, "user")
        ratios.append(ratio)
        cfg = ours[-1].get("config")
        lines.append(f"| {problem} | ratio ocplan/FD | {ratio:.2f} | {ratio_user:.2f} | | | "
                     f"config {cfg}, group {ours[-1].get('symmetry_group')} |")
    lines += ["", f"worst wall ratio: {max(ratios):.2f} (target <= 1.0)"]
    write_report(lines, args.out)


if __name__ == "__main__":
    main()
