"""LM-cut values and cost per call: ocplan's initial h next to pyperplan's
``lm_cut`` (its own grounding) and Fast Downward's ``lmcut()`` (the log line
"Initial heuristic value for lmcut"), and milliseconds per call on states
from seeded random walks.

    /work/venv/bin/python bench/lmcut.py [--problems visitall-opt11-strips/p03,...]
        [--no-pyperplan] [--no-fd] [--walks 30] [--out table.md]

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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problems", default=",".join(PROBLEMS))
    ap.add_argument("--no-pyperplan", action="store_true")
    ap.add_argument("--no-fd", action="store_true")
    ap.add_argument("--walks", type=int, default=30)
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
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
