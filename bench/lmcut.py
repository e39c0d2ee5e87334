"""LM-cut values and cost per call: ocplan's initial h next to pyperplan's
``lm_cut`` (its own grounding) and Fast Downward's ``lmcut()`` (the log line
"Initial heuristic value for lmcut"), and milliseconds per call on states
from seeded random walks.

    /work/venv/bin/python bench/lmcut.py [--problems visitall-opt11-strips/p03,...]
        [--no-pyperplan] [--no-fd] [--walks 30] [--out table.md]

With ``--astar`` it instead runs A* + LM-cut of ocplan (``python -m ocplan
solve --search astar --heuristic lmcut --json``; ``--ocplan-path DIR`` puts an
other checkout first on PYTHONPATH, e.g. an old commit from ``git archive``)
and Fast Downward (``astar(lmcut())``) on each problem and prints evaluated
states, search seconds and evaluations per second of both (ocplan's JSON
statistics ``evaluated`` and ``search_s``; FD's "Evaluated N state(s)" and
"Search time"), and the costs found:

    taskset -c 1 python bench/lmcut.py --astar --limit 20 --problems gripper/p03,...

pyperplan's LM-cut iterates over sets, so its value varies with PYTHONHASHSEED
(satellite p05: 22-25); run it with several seeds to see the range.
"""
from __future__ import annotations

import argparse
import logging
import random
import re
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from harness import FAST_DOWNWARD, IPC_DIR, PYTHON  # noqa: E402

PROBLEMS = ("pipesworld-notankage/p04 driverlog/p04 satellite/p05 visitall-opt11-strips/p03 "
            "mprime/p04 depot/p03 rovers/p03 miconic/p05 grid/p01 gripper/p03 blocks/p04 "
            "logistics00/p04 tpp/p04 zenotravel/p04 storage/p04").split()


def files(name: str) -> tuple[Path, Path]:
    domain, problem = name.split("/")
    return IPC_DIR / domain / "domain.pddl", IPC_DIR / domain / f"{problem}.pddl"


def ocplan_figures(name: str, walks: int) -> tuple[float, float, int]:
    """Initial h, ms per call over random-walk states, operators."""
    from ocplan.pddl import parse_domain_file, parse_problem_file
    from ocplan.search.heuristics.lmcut import LMCutHeuristic
    from ocplan.search.successors import SuccessorGenerator
    from ocplan.task.instantiate import instantiate

    dom, prob = files(name)
    task = instantiate(parse_domain_file(dom), parse_problem_file(prob))
    h = LMCutHeuristic(task).function
    succ = SuccessorGenerator(task).function
    keep = [~d for d in task.del_mask]
    rng = random.Random(1)
    states = []
    for _ in range(walks):
        s = task.init
        for _ in range(rng.randrange(1, 15)):
            ops = succ(s)
            if not ops:
                break
            o = rng.choice(ops)
            s = (s & keep[o]) | task.add_mask[o]
        states.append(s)
    start = time.process_time()
    for s in states:
        h(s)
    ms = (time.process_time() - start) / len(states) * 1e3
    return h(task.init), ms, len(task.operators)


def pyperplan_value(name: str) -> str:
    try:
        from pyperplan.heuristics.lm_cut import LmCutHeuristic
        from pyperplan.planner import _ground, _parse
        from pyperplan.search.searchspace import make_root_node
    except ImportError:
        return "n/a"
    logging.disable(logging.CRITICAL)
    dom, prob = files(name)
    try:
        task = _ground(_parse(str(dom), str(prob)))
        return f"{LmCutHeuristic(task)(make_root_node(task.initial_state)):g}"
    except Exception as exc:  # pyperplan does not parse every domain (mprime)
        return f"fails ({type(exc).__name__})"
    finally:
        logging.disable(logging.NOTSET)


def fd_value(name: str, timeout: float = 10.0) -> str:
    dom, prob = files(name)
    try:
        out = subprocess.run([str(PYTHON), str(FAST_DOWNWARD), str(dom), str(prob),
                              "--search", "astar(lmcut())"], capture_output=True, text=True,
                             timeout=timeout, cwd="/tmp").stdout
    except subprocess.TimeoutExpired as exc:
        out = exc.stdout.decode() if isinstance(exc.stdout, bytes) else (exc.stdout or "")
    except OSError:
        return "n/a"
    m = re.search(r"Initial heuristic value for lmcut: (\d+)", out)
    return m.group(1) if m else "?"


def ocplan_astar(name: str, limit: float, path: str | None) -> dict:
    import json
    import os

    dom, prob = files(name)
    env = dict(os.environ)
    if path:
        env["PYTHONPATH"] = path + os.pathsep + env.get("PYTHONPATH", "")
    cmd = [str(PYTHON), "-m", "ocplan", "solve", str(prob), "--domain", str(dom), "--search",
           "astar", "--heuristic", "lmcut", "--json", "--quiet", "--time-limit", f"{limit:g}"]
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=limit + 10,
                             cwd="/tmp", env=env).stdout
        data = json.loads(out.strip().splitlines()[-1])
    except (subprocess.TimeoutExpired, json.JSONDecodeError, IndexError):
        return {"status": "killed"}
    st = data.get("statistics") or {}
    return {"status": data.get("status", "?"), "cost": data.get("cost"),
            "evaluated": st.get("evaluated"), "search_s": st.get("search_s")}


def fd_astar(name: str, limit: float) -> dict:
    dom, prob = files(name)
    cmd = [str(PYTHON), str(FAST_DOWNWARD), "--overall-time-limit", f"{int(limit)}s",
           "--plan-file", "/tmp/lmcut-bench-fd.plan", str(dom), str(prob),
           "--search", "astar(lmcut())"]
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=limit + 10,
                             cwd="/tmp").stdout
    except subprocess.TimeoutExpired:
        return {"status": "killed"}
    ev = re.findall(r"Evaluated (\d+) state", out)
    tm = re.findall(r"Search time: ([\d.]+)s", out)
    cost = re.findall(r"Plan cost: (\d+)", out)
    return {"status": "solved" if cost else "unsolved", "cost": int(cost[-1]) if cost else None,
            "evaluated": int(ev[-1]) if ev else None, "search_s": float(tm[-1]) if tm else None}


def rate(r: dict) -> str:
    if r.get("evaluated") and r.get("search_s"):
        return f"{r['evaluated'] / r['search_s']:.0f}"
    return "-"


def astar_table(problems: list[str], limit: float, path: str | None, no_fd: bool) -> list[str]:
    lines = ["| problem | ocplan status | ocplan cost | ocplan evaluated | ocplan search s | "
             "ocplan evals/s | FD status | FD cost | FD evaluated | FD search s | FD evals/s | "
             "FD/ocplan |", "|---" * 12 + "|"]
    print("\n".join(lines), flush=True)
    for name in problems:
        o = ocplan_astar(name, limit, path)
        f = {"status": "-"} if no_fd else fd_astar(name, limit)
        ratio = "-"
        if rate(o) != "-" and rate(f) != "-":
            ratio = f"{float(rate(f)) / float(rate(o)):.1f}"
        cells = [name, o["status"], o.get("cost"), o.get("evaluated"), o.get("search_s"), rate(o),
                 f["status"], f.get("cost"), f.get("evaluated"), f.get("search_s"), rate(f), ratio]
        line = "| " + " | ".join("-" if c is None else (f"{c:.2f}" if isinstance(c, float) else
                                                        str(c)) for c in cells) + " |"
        print(line, flush=True)
        lines.append(line)
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problems", default=",".join(PROBLEMS))
    ap.add_argument("--no-pyperplan", action="store_true")
    ap.add_argument("--no-fd", action="store_true")
    ap.add_argument("--walks", type=int, default=30)
    ap.add_argument("--out", default=None)
    ap.add_argument("--astar", action="store_true",
                    help="A* + LM-cut runs of ocplan and FD: evaluations per second")
    ap.add_argument("--limit", type=float, default=20.0, help="seconds per --astar run")
    ap.add_argument("--ocplan-path", default=None,
                    help="put this directory first on PYTHONPATH for ocplan's --astar runs")
    args = ap.parse_args()
    if args.astar:
        lines = astar_table(args.problems.split(","), args.limit, args.ocplan_path, args.no_fd)
        if args.out:
            Path(args.out).write_text("\n".join(lines) + "\n")
        return
    lines = ["| problem | operators | ocplan h0 | pyperplan h0 | FD h0 | ocplan ms/call |",
             "|---|---|---|---|---|---|"]
    print("\n".join(lines), flush=True)
    for name in args.problems.split(","):
        h0, ms, n_ops = ocplan_figures(name, args.walks)
        pp = "-" if args.no_pyperplan else pyperplan_value(name)
        fd = "-" if args.no_fd else fd_value(name)
        line = f"| {name} | {n_ops} | {h0:g} | {pp} | {fd} | {ms:.2f} |"
        print(line, flush=True)
        lines.append(line)
    if args.out:
        out = Path(args.out)
        if out.exists():
            sys.exit(f"bench/lmcut.py: {out} exists; not overwriting it")
        out.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
