#!/usr/bin/env python3
"""Same plan under every PYTHONHASHSEED?

Runs each configuration on a few IPC problems once per hash seed and compares
the plans found (the exact action sequence).  ocplan must give one plan per
problem; pyperplan is shown alongside, since its plans (and sometimes its
coverage) change with the seed.

    python bench/determinism.py [--seeds 0,1,2,3,4] [--problems blocks/p04,...]
                                [--configs ocplan-default,pyperplan-gbfs-hff]
"""
from __future__ import annotations

import argparse
import datetime as _dt
import os
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import harness  # noqa: E402
import plancheck  # noqa: E402
from run_ipc import run_one  # noqa: E402

DEFAULT_PROBLEMS = ["blocks/p04", "gripper/p03", "logistics00/p03", "depot/p02",
                    "driverlog/p03", "satellite/p03", "rovers/p03", "zenotravel/p03",
                    "miconic/p04", "storage/p03", "mprime/p02", "termes-opt18-strips/p01"]
DEFAULT_CONFIGS = ["ocplan-default", "ocplan-gbfs-hff", "ocplan-astar-lmcut",
                   "pyperplan-gbfs-hff"]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="plans across PYTHONHASHSEED values")
    ap.add_argument("--seeds", default="0,1,2,3,4")
    ap.add_argument("--problems", default=",".join(DEFAULT_PROBLEMS),
                    help="comma-separated DOMAIN/PROBLEM keys")
    ap.add_argument("--configs", default=",".join(DEFAULT_CONFIGS))
    ap.add_argument("--limit", type=float, default=20.0, help="seconds per run")
    ap.add_argument("--out", default=str(harness.BENCH_DIR / "results" / "determinism.md"))
    args = ap.parse_args(argv)
    harness.exit_on_sigterm()

    seeds = [s.strip() for s in args.seeds.split(",") if s.strip()]
    index = {p.key: p for p in harness.ipc_problems()}
    try:
        problems = [index[k.strip()] for k in args.problems.split(",") if k.strip()]
    except KeyError as e:
        print(f"error: unknown problem {e}", file=sys.stderr)
        return 2
    try:
        configs = [harness.resolve_config(c.strip()) for c in args.configs.split(",")]
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2

    table = []
    ocplan_ok = True
    with tempfile.TemporaryDirectory(prefix="ocplan-determinism-") as tmp:
        for cfg in configs:
            for prob in problems:
                plans, statuses = {}, []
                for seed in seeds:
                    env = dict(os.environ, PYTHONHASHSEED=seed)
                    pdir = Path(tmp) / f"seed{seed}"
                    row = run_one(cfg, prob, args.limit, 1.0, env, pdir, False)
                    statuses.append(row["status"])
                    plan_file = pdir / cfg.name / f"{prob.domain_name}-{prob.name}.plan"
                    if row["status"] == "solved" and plan_file.exists():
                        plans[seed] = tuple(plancheck.read_plan(plan_file.read_text()))
                    print(f"{cfg.name:22s} {prob.key:30s} seed {seed:>3}: {row['status']:9s} "
                          f"{float(row['wall_s']):6.2f} s  len {row['plan_length'] or '-'}  "
                          f"valid {row['valid'] or '-'}", flush=True)
                distinct = len(set(plans.values()))
                lengths = sorted({len(p) for p in plans.values()})
                same = distinct <= 1 and len(set(statuses)) == 1
                if cfg.planner == "ocplan" and not same:
                    ocplan_ok = False
                verdict = ("yes" if plans else "yes (no plan: " + statuses[0] + ")") if same \
                    else "NO"
                table.append((cfg.name, prob.key, f"{len(plans)}/{len(seeds)}", distinct,
                              ",".join(map(str, lengths)) or "-", verdict))

    lines = ["# Plans across PYTHONHASHSEED values", "",
             f"- date: {_dt.datetime.now(_dt.timezone.utc):%Y-%m-%d %H:%M UTC}",
             f"- seeds: {', '.join(seeds)}; limit {args.limit:g} s per run",
             f"- ocplan: {'the same plan (and status) under every seed' if ocplan_ok else 'PLANS DIFFER ACROSS SEEDS'}",
             "", "| config | problem | solved | distinct plans | plan lengths | identical |",
             "|---|---|---|---|---|---|"]
    lines += [f"| {' | '.join(map(str, row))} |" for row in table]
    print()
    harness.write_report(lines, args.out)
    return 0 if ocplan_ok else 1


if __name__ == "__main__":
    sys.exit(main())
