"""Optimal planning on the paper's 16-step problems: ocplan --optimal against
Fast Downward's fastest optimal configuration, A* with the blind heuristic.

Every run is a whole process (start-up, parsing, instantiation, search), timed
by wall clock and by the child's user CPU (the machine is shared: the user CPU
shows what the wall time hides).  Medians over ``--runs`` runs; the ratio is
ocplan's median wall time over Fast Downward's, measured in the same session.

    /work/venv/bin/python bench/optimal_paper16.py [--runs 3] [--heuristic blind]
        [--ocplan cli|orbit] [--out bench/results/optimal_paper16.md]

``--ocplan cli`` (default) runs ``ocplan solve --optimal``; ``--ocplan orbit``
runs this file's ``--solve`` worker, which does what ``--optimal`` does once
api.solve is wired to ``ocplan.search.symmetry.symmetric_instantiate`` and
``ocplan.search.orbit.solve_optimal`` (load, unit costs, symmetric
instantiation, then LM-cut or, where LM-cut is costly as on paper-16, blind
orbit A*), for measuring before that wiring lands.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PYTHON = sys.executable


def fast_downward_script() -> Path:
    """fast-downward.py inside the installed up_fast_downward package."""
    import importlib.util

    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        sys.exit("up_fast_downward is not installed in this Python")
    return Path(list(spec.submodule_search_locations)[0]) / "downward" / "fast-downward.py"
PROBLEMS = ("domains/oc/paper-16.pddl", "domains/hybrid/paper-16.pddl")


TIMEOUT_S = 300


def timed(cmd: list[str], cwd: str) -> tuple[float, float, subprocess.CompletedProcess]:
    """Run ``cmd`` (killed after TIMEOUT_S); (wall seconds, the child's user CPU
    seconds, the process; returncode None and empty output after a kill)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        proc = subprocess.CompletedProcess(cmd, None, "", f"killed after {TIMEOUT_S} s")
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, after.ru_utime - before.ru_utime, proc


def run_fast_downward(problem: str) -> dict:
    domain = str(Path(problem).parent / "domain.pddl")
    with tempfile.TemporaryDirectory() as tmp:
        wall, user, proc = timed([PYTHON, str(fast_downward_script()), str(ROOT / domain),
                                  str(ROOT / problem), "--search", "astar(blind())"], tmp)
    out = proc.stdout
    length = re.search(r"Plan length: (\d+) step", out)
    expanded = re.findall(r"Expanded (\d+) state", out)
    return {"wall": wall, "user": user, "plan_length": int(length.group(1)) if length else None,
            "expanded": int(expanded[-1]) if expanded else None, "optimal": bool(length),
            **({} if length else {"error": (proc.stderr or out)[-500:]})}


def run_ocplan(problem: str, mode: str, heuristic: str | None) -> dict:
    if mode == "cli":
        cmd = [PYTHON, "-m", "ocplan", "solve", problem, "--optimal", "--json"]
        if heuristic:
            cmd += ["--heuristic", heuristic]
    else:
        cmd = [PYTHON, str(Path(__file__).resolve()), "--solve", problem]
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


def solve_worker(problem: str, heuristic: str | None) -> None:
    """What ``ocplan solve --optimal`` does with symmetry wired in; prints JSON."""
    from ocplan import api
    from ocplan.search import solve_task
    from ocplan.search.orbit import solve_optimal
    from ocplan.search.symmetry import symmetric_instantiate

    t0 = time.perf_counter()
    dom, prob, _, _ = api.load(None, problem)
    task = symmetric_instantiate(api._unit_costs_without_metric(dom, prob), prob)
    t1 = time.perf_counter()
    if heuristic:
        result = solve_task(task, search="astar", heuristic=heuristic)
    else:
        result = solve_optimal(task)
    t2 = time.perf_counter()
    stats = {"instantiate_s": round(t1 - t0, 3), "search_s": round(t2 - t1, 3),
             "expanded": result.stats.expanded, "generated": result.stats.generated,
             **result.stats.extra}
    print(json.dumps({"status": result.status.value, "optimal": result.status.value ==
                      "solved-optimally",
                      "plan": None if result.plan is None else [str(s) for s in result.plan],
                      "config": result.config, "statistics": stats}))


def median(rows: list[dict], key: str):
    values = [r[key] for r in rows if r.get(key) is not None]
    return statistics.median(values) if values else None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--heuristic", default=None, help="heuristic for ocplan (default: its own)")
    ap.add_argument("--ocplan", choices=("cli", "orbit"), default="cli")
    ap.add_argument("--out", default=None, help="also write the Markdown table here")
    ap.add_argument("--solve", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.solve:
        solve_worker(args.solve, args.heuristic)
        return
    lines = [f"# ocplan --optimal vs Fast Downward astar(blind()), medians of {args.runs} runs",
             "", f"load average at start: {os.getloadavg()[0]:.2f}; ocplan runner: {args.ocplan}",
             "", "| problem | planner | wall s | user s | expanded | plan | optimal |",
             "|---|---|---|---|---|---|---|"]
    ratios = []
    for problem in PROBLEMS:
        ours, fd = [], []
        for _ in range(args.runs):  # interleaved, so both see the same machine load
            ours.append(run_ocplan(problem, args.ocplan, args.heuristic))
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
    text = "\n".join(lines)
    print(text)
    if args.out:
        Path(args.out).write_text(text + "\n")


if __name__ == "__main__":
    main()
