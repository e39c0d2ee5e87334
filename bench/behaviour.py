#!/usr/bin/env python3
"""Same behaviour before and after a change: plans, costs and expansion counts.

A refactoring must not change what the planner does.  This records, for the
IPC problems of tests/data/ipc and the paper's problems in domains/, what
``ocplan.api.solve`` returns under the default, GBFS+hFF and ``--optimal``
configurations (status, plan, cost, expanded/generated/evaluated), in
process, one JSON object per run; ``--compare`` lists every difference
between two recordings (timings aside; a run that timed out in either is
skipped: where it stopped depends on the machine).

    python bench/behaviour.py --out before.json [--configs default,optimal] [--first N]
    python bench/behaviour.py --compare before.json after.json
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CONFIGS = {
    "default": {},
    "gbfs-hff": {"search": "gbfs", "heuristic": "hff"},
    "optimal": {"optimal": True},
}
COMPARED = ("status", "plan", "cost", "expanded", "generated", "evaluated")


def problems(first: int | None) -> list[tuple[str, Path, Path]]:
    out = []
    for folder in sorted((ROOT / "tests" / "data" / "ipc").iterdir()):
        if not folder.is_dir():
            continue
        files = sorted(p for p in folder.glob("p*.pddl") if "domain" not in p.name)
        for p in files[:first]:
            out.append((f"{folder.name}/{p.stem}", folder / "domain.pddl", p))
    for family in ("oc", "hybrid", "bidot"):
        folder = ROOT / "domains" / family
        for p in sorted(folder.glob("*.pddl")):
            if p.name != "domain.pddl":
                out.append((f"{family}/{p.stem}", folder / "domain.pddl", p))
    return out


def record(out: Path, configs: list[str], first: int | None, limit: float) -> None:
    from ocplan.api import solve

    with out.open("w") as f:
        for key, domain, problem in problems(first):
            for name in configs:
                t = time.perf_counter()
                r = solve(problem, domain, time_limit=limit, **CONFIGS[name])
                s = r.statistics
                row = {"problem": key, "config": name, "status": r.status.value,
                       "plan": None if r.plan is None else [str(x) for x in r.plan.steps],
                       "cost": r.cost, "expanded": s.get("expanded"),
                       "generated": s.get("generated"), "evaluated": s.get("evaluated"),
                       "seconds": round(time.perf_counter() - t, 3)}
                f.write(json.dumps(row) + "\n")
                f.flush()
                print(f"{key:40s} {name:9s} {row['status']:17s} {row['seconds']:7.2f} s",
                      flush=True)


def compare(a: Path, b: Path) -> int:
    def load(p):
        return {(r["problem"], r["config"]): r for r in map(json.loads, p.open())}

    before, after = load(a), load(b)
    differences = compared = 0
    for key in sorted(before.keys() & after.keys()):
        x, y = before[key], after[key]
        if "timeout" in (x["status"], y["status"]):
            continue
        compared += 1
        diff = [f for f in COMPARED if x[f] != y[f]]
        if diff:
            differences += 1
            print(f"{key[0]} {key[1]}: " + ", ".join(
                f"{f} {x[f] if f != 'plan' else len(x[f] or [])} -> "
                f"{y[f] if f != 'plan' else len(y[f] or [])}" for f in diff))
    missing = sorted(before.keys() ^ after.keys())
    print(f"{compared} runs compared, {differences} differ"
          + (f", {len(missing)} in one recording only" if missing else ""))
    return 1 if differences else 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path)
    ap.add_argument("--compare", nargs=2, type=Path, metavar=("BEFORE", "AFTER"))
    ap.add_argument("--configs", default=",".join(CONFIGS))
    ap.add_argument("--first", type=int, default=None, help="first N problems per IPC domain")
    ap.add_argument("--limit", type=float, default=20.0, help="time limit per run, seconds")
    args = ap.parse_args(argv)
    if args.compare:
        return compare(*args.compare)
    if args.out is None:
        ap.error("give --out FILE or --compare BEFORE AFTER")
    configs = args.configs.split(",")
    unknown = [c for c in configs if c not in CONFIGS]
    if unknown:
        ap.error(f"unknown configuration(s) {', '.join(unknown)}; known: {', '.join(CONFIGS)}")
    record(args.out, configs, args.first, args.limit)
    return 0


if __name__ == "__main__":
    sys.exit(main())
