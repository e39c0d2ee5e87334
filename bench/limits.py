#!/usr/bin/env python3
"""Do ``--time-limit`` and ``--memory-limit`` hold?  Issue 14's limit target:
a run under ``--time-limit T`` ends by T + max(0.5 s, 5 % of T), whatever
stage it is in, with exit 20 (or 0 when a plan was found), and a run under
``--memory-limit M`` stops near M with exit 21.

Each case is one whole ``ocplan solve`` process (interpreter start included):
problems of the sat set whose search, landmarks or instantiation outlast the
limits, and two generated ones that stop in parsing (a 4 MB problem file) and
in instantiation (a five-parameter action over 40 objects).  Prints a
Markdown table: case, limit, wall time, the allowance, exit code, the stage
the run stopped in, peak memory, and whether the limit held.

    python bench/limits.py [--limits 1,3,10] [--sat-dir ../shared/benchmarks/sat]
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import harness  # noqa: E402

SAT_PROBLEMS = ("tidybot-sat11-strips/p01", "parking-sat11-strips/p03",
                "termes-sat18-strips/p03", "spider-sat18-strips/p03",
                "tetris-sat14-strips/p03", "floortile-sat11-strips/p03")
MEMORY_LIMIT_MB = 150.0
MEMORY_SLACK_MB = 30.0  # the limit is read every 50 ms: a few ticks of growth

GROUNDING_DOMAIN = """(define (domain big) (:predicates (o ?x) (done ?a ?b ?c ?d ?e))
  (:action make :parameters (?a ?b ?c ?d ?e)
    :precondition (and (o ?a) (o ?b) (o ?c) (o ?d) (o ?e)) :effect (done ?a ?b ?c ?d ?e)))"""


def generated(workdir: Path) -> dict[str, Path]:
    """The parsing case (a 4 MB problem) and the instantiation case."""
    out = {}
    for name, n in (("parsing-4MB", 300_000), ("grounding-40", 40)):
        d = workdir / name
        d.mkdir()
        (d / "domain.pddl").write_text(GROUNDING_DOMAIN)
        objects = " ".join(f"x{i}" for i in range(n))
        facts = " ".join(f"(o x{i})" for i in range(n))
        (d / "p.pddl").write_text(f"(define (problem big) (:domain big) (:objects {objects}) "
                                  f"(:init {facts}) (:goal (done x0 x1 x2 x3 x4)))")
        out[name] = d / "p.pddl"
    return out


def allowance(limit: float) -> float:
    return limit + max(0.5, 0.05 * limit)


def run_case(name: str, problem: Path, args: list[str], workdir: Path) -> dict:
    argv = [str(harness.PYTHON), "-m", "ocplan", "solve", "--quiet", "--json", *args,
            str(problem)]
    m = harness.run_measured(argv, workdir, hard_limit_s=120)
    stage = "-"
    rss = m.peak_rss_mb  # floored by this script's own memory (harness.run_measured)
    try:
        stats = json.loads(m.stdout.strip().splitlines()[-1]).get("statistics") or {}
        stage = stats.get("stopped_in") or ("search" if m.returncode in (20, 21) else "-")
        rss = stats.get("peak_memory_mb") or rss  # the run's own reading
    except (json.JSONDecodeError, IndexError):
        pass
    return {"case": name, "args": " ".join(args), "wall": m.wall_s, "rss": rss,
            "code": m.returncode, "stage": stage}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--limits", default="1,3,10", help="time limits in seconds")
    ap.add_argument("--sat-dir", type=Path,
                    default=harness.BENCH_DIR.parent.parent / "shared" / "benchmarks" / "sat")
    args = ap.parse_args()
    limits = [float(x) for x in args.limits.split(",")]
    print(harness.machine_note())
    print()
    print("| case | limit | wall s | allowed s | exit | stopped in | peak MiB | holds |")
    print("|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        cases = {**generated(work),
                 **{p: args.sat_dir / f"{p}.pddl" for p in SAT_PROBLEMS
                    if (args.sat_dir / f"{p}.pddl").exists()}}
        failures = 0
        for name, problem in cases.items():
            for t in limits:
                r = run_case(name, problem, ["--time-limit", f"{t:g}"], work)
                ok = r["wall"] <= allowance(t) and r["code"] in (0, 20)
                failures += not ok
                print(f"| {name} | --time-limit {t:g} | {r['wall']:.2f} | {allowance(t):.2f} | "
                      f"{r['code']} | {r['stage']} | {r['rss']:.0f} | {'yes' if ok else 'NO'} |",
                      flush=True)
        for name in ("grounding-40",):
            r = run_case(name, cases[name], ["--memory-limit", f"{MEMORY_LIMIT_MB:g}"], work)
            ok = r["code"] == 21 and r["rss"] <= MEMORY_LIMIT_MB + MEMORY_SLACK_MB
            failures += not ok
            print(f"| {name} | --memory-limit {MEMORY_LIMIT_MB:g} | {r['wall']:.2f} | - | "
                  f"{r['code']} | {r['stage']} | {r['rss']:.0f} | {'yes' if ok else 'NO'} |")
    print()
    print(f"{failures} limit(s) not held")


if __name__ == "__main__":
    main()
