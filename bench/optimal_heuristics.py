"""Which configuration should ``--optimal`` use?  Orbit A* with blind and with
LM-cut, plain A* with LM-cut (no symmetry), and ``solve_optimal`` (orbit A*,
blind up to 2^17 states, then LM-cut), on IPC problems and the paper's two.

Each run is a fresh process with an in-process time limit (instantiation
included); the table gives status, expansions and seconds per configuration.

    /work/venv/bin/python bench/optimal_heuristics.py [--time-limit 10]
        [--configs plain-lmcut,orbit-lmcut,orbit-blind,optimal]
        [--problems blocks/p03,...] [--out bench/results/optimal_heuristics.md]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from harness import IPC_DIR, write_report  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
IPC = IPC_DIR  # tests/data/ipc of the repository, or $OCPLAN_IPC_DIR
CONFIGS = ("plain-lmcut", "orbit-lmcut", "orbit-blind", "optimal")
PROBLEMS = (
    "blocks/p03 blocks/p04 childsnack-opt14-strips/p01 depot/p02 depot/p03 driverlog/p03 "
    "driverlog/p04 grid/p01 gripper/p02 gripper/p03 gripper/p04 logistics00/p02 logistics00/p03 "
    "logistics00/p04 miconic/p04 mprime/p01 mprime/p02 pipesworld-notankage/p02 "
    "pipesworld-notankage/p03 rovers/p03 satellite/p02 satellite/p03 storage/p03 storage/p04 "
    "termes-opt18-strips/p01 tpp/p03 tpp/p04 visitall-opt11-strips/p02 visitall-opt11-strips/p03 "
    "zenotravel/p03 zenotravel/p04 paper/oc paper/hybrid").split()


def problem_file(name: str) -> str:
    if name.startswith("paper/"):
        return str(ROOT / "domains" / name.split("/")[1] / "paper-16.pddl")
    return str(IPC / f"{name}.pddl")


def worker(problem: str, config: str, limit: float) -> None:
    t0 = time.perf_counter()
    from ocplan import api
    from ocplan.search import solve_task
    from ocplan.search.policy import solve_optimal
    from ocplan.search.symmetry import symmetric_instantiate
    from ocplan.task.instantiate import instantiate

    dom, prob, _, _ = api.load(None, problem)
    dom = api._unit_costs_without_metric(dom, prob)
    task = instantiate(dom, prob) if config == "plain-lmcut" else symmetric_instantiate(dom, prob)
    t1 = time.perf_counter()
    remaining = max(0.1, limit - (t1 - t0))
    if config == "optimal":
        r = solve_optimal(task, time_limit=remaining)
    else:
        r = solve_task(task, search="astar", heuristic=config.split("-")[1], time_limit=remaining)
    t2 = time.perf_counter()
    print(json.dumps({"status": r.status.value, "cost": r.plan.cost if r.plan else None,
                      "expanded": r.stats.expanded, "group": r.stats.extra.get("symmetry_group", 1),
                      "phase": r.config.get("phase"), "prep_s": round(t1 - t0, 3),
                      "total_s": round(t2 - t0, 3)}))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--time-limit", type=float, default=10.0)
    ap.add_argument("--configs", default=",".join(CONFIGS))
    ap.add_argument("--problems", default=",".join(PROBLEMS))
    ap.add_argument("--out", default=None)
    ap.add_argument("--worker", nargs=3, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        worker(args.worker[0], args.worker[1], float(args.worker[2]))
        return
    configs = args.configs.split(",")
    rows = []
    for name in args.problems.split(","):
        row = {"problem": name}
        for config in configs:
            t = time.perf_counter()
            try:
                # plain A* checks its limit every 256 expansions: with a slow
                # heuristic it can overshoot by minutes, hence the hard kill
                proc = subprocess.run([sys.executable, __file__, "--worker", problem_file(name),
                                       config, str(args.time_limit)], capture_output=True,
                                      text=True, timeout=args.time_limit * 2 + 20)
                row[config] = json.loads(proc.stdout.strip().splitlines()[-1])
            except subprocess.TimeoutExpired:
                row[config] = {"status": "killed (limit overshot)"}
            except (json.JSONDecodeError, IndexError):
                row[config] = {"status": "error", "error": proc.stderr[-300:]}
            row[config]["wall_s"] = round(time.perf_counter() - t, 3)
        rows.append(row)
        print(json.dumps(row), flush=True)
    lines = [f"# --optimal configurations, time limit {args.time_limit} s per run",
             "", f"load average at the end: {os.getloadavg()[0]:.2f} (2 cores, shared machine)",
             "", "| problem | " + " | ".join(configs) + " |",
             "|---|" + "---|" * len(configs)]
    solved = dict.fromkeys(configs, 0)
    for row in rows:
        cells = []
        for c in configs:
            r = row[c]
            ok = r["status"] == "solved-optimally"
            solved[c] += ok
            cells.append(f"{r['total_s']:.2f} s, {r['expanded']} exp, G={r['group']}"
                         + (f", {r['phase']}" if r.get("phase") else "") if ok
                         else r["status"])
        lines.append(f"| {row['problem']} | " + " | ".join(cells) + " |")
    lines.append("| **solved** | " + " | ".join(str(solved[c]) for c in configs) + " |")
    write_report(lines, args.out)


if __name__ == "__main__":
    main()
