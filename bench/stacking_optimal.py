"""Optimal planning on bigger stacking tasks (issue 13, part 5): ``ocplan solve
--optimal`` against Fast Downward's blind A* on random 5-block instances of
both encodings.

For each seed, ``ocplan generate stacking --blocks N --seed S`` writes the oc
and the hybrid problem of one scene; each planner solves it as a whole
process (start-up, parsing, instantiation, search) with a hard limit, timed by
wall clock, with its peak resident memory.  The report gives per instance the
wall time, expansions, memory and plan length of both, and per encoding the
median wall times and their ratio (target: ocplan at most 0.25x).  Plan
lengths must agree (both prove optimality).

    python bench/stacking_optimal.py [--blocks 5] [--seeds 0-9] [--encodings oc,hybrid]
        [--limit 600] [--out bench/results/stacking-optimal-b5.md]

Runs one process at a time; pin it to a core (``taskset -c 1``) on a shared machine.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from harness import (  # noqa: E402
    code_version, fast_downward_script, fd_log_figures, machine_note, median, run_measured,
    write_report,
)

PYTHON = sys.executable


def seeds(spec: str) -> list[int]:
    out: list[int] = []
    for part in spec.split(","):
        lo, _, hi = part.partition("-")
        out += list(range(int(lo), int(hi or lo) + 1))
    return out


def run_ocplan(problem: Path, limit: float) -> dict:
    m = run_measured([PYTHON, "-m", "ocplan", "solve", str(problem), "--optimal", "--json",
                      "--time-limit", str(limit)], problem.parent, limit + 10)
    row = {"wall": m.wall_s, "mib": m.peak_rss_mb, "length": None, "expanded": None,
           "optimal": False, "phase": None}
    try:
        data = json.loads(m.stdout)
    except json.JSONDecodeError:
        return {**row, "error": "killed" if m.killed else (m.stderr or m.stdout)[-300:]}
    st = data.get("statistics") or {}
    plan = data.get("plan")
    return {**row, "length": None if plan is None else len(plan), "expanded": st.get("expanded"),
            "optimal": bool(data.get("optimal")), "phase": (data.get("config") or {}).get("phase"),
            "group": st.get("symmetry_group")}


def run_fast_downward(problem: Path, limit: float) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        m = run_measured([PYTHON, str(fast_downward_script()), str(problem.parent / "domain.pddl"),
                          str(problem), "--search", "astar(blind())"], Path(tmp), limit)
    fig = fd_log_figures(m.stdout)
    solved = fig["length"] is not None
    return {"wall": m.wall_s, "mib": m.peak_rss_mb, "length": fig["length"],
            "expanded": fig["expanded"], "optimal": solved,
            **({} if solved else {"error": "killed" if m.killed else m.stdout[-300:]})}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--blocks", type=int, default=5)
    ap.add_argument("--seeds", default="0-9", help="e.g. 0-9 or 0,3,5")
    ap.add_argument("--encodings", default="oc,hybrid")
    ap.add_argument("--limit", type=float, default=600.0, help="seconds per run")
    ap.add_argument("--out", default=None, help="also write the Markdown report here")
    args = ap.parse_args()
    encodings = args.encodings.split(",")
    lines = [f"# ocplan --optimal against Fast Downward's blind A*, {args.blocks}-block stacking",
             "", f"- command: `python bench/stacking_optimal.py {' '.join(sys.argv[1:])}`",
             f"- {machine_note()}", f"- ocplan code: {code_version()}",
             f"- limit {args.limit:g} s per run (a run cut off counts at the limit: a lower bound)",
             "", "| encoding | seed | ocplan s | FD s | ratio | ocplan expanded | FD expanded | "
             "ocplan MiB | FD MiB | length (ocplan/FD) | ocplan phase |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    summary = []
    with tempfile.TemporaryDirectory() as tmp:
        for enc in encodings:
            ours_t, fd_t = [], []
            for seed in seeds(args.seeds):
                subprocess.run([PYTHON, "-m", "ocplan", "generate", "stacking", "--blocks",
                                str(args.blocks), "--seed", str(seed), "--encoding", enc,
                                "--out", tmp], check=True, capture_output=True)
                problem = Path(tmp) / enc / f"stacking-b{args.blocks}-s{seed}.pddl"
                ours = run_ocplan(problem, args.limit)
                fd = run_fast_downward(problem, args.limit)
                ours_t.append(min(ours["wall"], args.limit))
                fd_t.append(min(fd["wall"], args.limit))
                agree = "" if ours["length"] == fd["length"] else " **differ**"
                row = (f"| {enc} | {seed} | {ours['wall']:.1f} | {fd['wall']:.1f} | "
                       f"{ours['wall'] / fd['wall']:.2f} | {ours['expanded']} | {fd['expanded']} | "
                       f"{ours['mib']:.0f} | {fd['mib']:.0f} | {ours['length']}/{fd['length']}{agree} | "
                       f"{ours['phase']} |")
                print(row, flush=True)  # progress; the report follows at the end
                lines.append(row)
                for who, run in (("ocplan", ours), ("FD", fd)):
                    if run.get("error"):
                        lines.append(f"| | | {who} error: {run['error']!r} | | | | | | | | |")
            summary.append(f"- {enc}: median wall ocplan {median(ours_t):.1f} s, Fast Downward "
                           f"{median(fd_t):.1f} s: ratio of medians **{median(ours_t) / median(fd_t):.2f}** "
                           f"(target <= 0.25)")
    write_report(lines[:6] + ["", "## Summary", ""] + summary + ["", "## Per instance"] + lines[6:],
                 args.out)


if __name__ == "__main__":
    main()
