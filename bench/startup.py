#!/usr/bin/env python3
"""Start-up cost of ``ocplan solve`` on a trivial problem, and its imports.

Measures the median whole-process wall time of N runs of
``ocplan solve bench/data/trivial/p01.pddl --quiet`` (target <= 0.15 s),
next to the floor set by the interpreter (``python -c pass``,
``python -c "import click"``), and checks that solving imports none of
numpy, scipy, pybullet or matplotlib.  ``-X importtime`` shows the most
expensive top-level imports.

    python bench/startup.py [--runs 20] [--out bench/results/startup.md]
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import harness  # noqa: E402

TRIVIAL = harness.BENCH_DIR / "data" / "trivial"
HEAVY = ("numpy", "scipy", "pybullet", "matplotlib")
TARGET_S = 0.15

# Runs the CLI's solve in-process, then lists the heavy modules it imported.
_IMPORT_PROBE = """
import json, sys
from ocplan.cli import main
try:
    main(sys.argv[1:])
except SystemExit as e:
    code = e.code
else:
    code = 0
heavy = sorted(m for m in sys.modules if m.split('.')[0] in {heavy!r})
print(json.dumps({{"exit": code, "heavy": heavy, "modules": len(sys.modules)}}), file=sys.stderr)
"""


def time_runs(argv: list[str], runs: int) -> tuple[list[float], list[int | None], list[float]]:
    """Wall seconds, exit codes and CPU seconds (user + system) of each run."""
    walls, codes, cpus = [], [], []
    with tempfile.TemporaryDirectory(prefix="ocplan-startup-") as tmp:
        for _ in range(runs):
            m = harness.run_measured(argv, Path(tmp), 30.0)
            walls.append(m.wall_s)
            codes.append(m.returncode)
            cpus.append(m.cpu_s)
    return walls, codes, cpus


def import_probe(solve_args: list[str]) -> dict:
    code = _IMPORT_PROBE.format(heavy=HEAVY)
    r = subprocess.run([str(harness.PYTHON), "-c", code, *solve_args],
                       capture_output=True, text=True, timeout=60)
    last = r.stderr.strip().splitlines()[-1] if r.stderr.strip() else "{}"
    try:
        return json.loads(last)
    except json.JSONDecodeError:
        return {"error": r.stderr.strip()[-300:]}


def importtime_top(solve_args: list[str], n: int = 12) -> list[tuple[int, str]]:
    """The n top-level imports with the largest cumulative time (µs)."""
    code = "import sys\nfrom ocplan.cli import main\ntry:\n    main(sys.argv[1:])\n" \
           "except SystemExit:\n    pass\n"
    r = subprocess.run([str(harness.PYTHON), "-X", "importtime", "-c", code, *solve_args],
                       capture_output=True, text=True, timeout=60)
    rows = []
    for line in r.stderr.splitlines():
        if not line.startswith("import time:") or "cumulative" in line:
            continue
        parts = line.split("|")
        if len(parts) != 3:
            continue
        name = parts[2].rstrip()
        if name.startswith("  "):       # nested import: counted in its parent
            continue
        rows.append((int(parts[1].strip()), name.strip()))
    rows.sort(reverse=True)
    return rows[:n]


def _row(label: str, walls: list[float], cpus: list[float]) -> str:
    return (f"| {label} | {harness.median(walls):.3f} | {min(walls):.3f} | {max(walls):.3f} | "
            f"{harness.median(cpus):.3f} |")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="ocplan solve start-up time and imports")
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--problem", default=str(TRIVIAL / "p01.pddl"))
    ap.add_argument("--domain", default=str(TRIVIAL / "domain.pddl"))
    ap.add_argument("--out", default=str(harness.BENCH_DIR / "results" / "startup.md"))
    args = ap.parse_args(argv)

    solve_args = ["solve", args.problem, "--domain", args.domain, "--quiet"]
    ocplan_walls, codes, ocplan_cpu = time_runs([str(harness.OCPLAN), *solve_args], args.runs)
    floor_walls, _, floor_cpu = time_runs([str(harness.PYTHON), "-c", "pass"], args.runs)
    click_walls, _, click_cpu = time_runs([str(harness.PYTHON), "-c", "import click"],
                                          args.runs)
    probe = import_probe(solve_args)
    top = importtime_top(solve_args)

    med = harness.median(ocplan_walls)
    ok_runs = sum(c == 0 for c in codes)
    heavy = probe.get("heavy")
    lines = [
        "# ocplan solve start-up", "",
        f"- date: {_dt.datetime.now(_dt.timezone.utc):%Y-%m-%d %H:%M UTC}",
        f"- machine: {harness.machine_note()}",
        f"- command: `ocplan {' '.join(solve_args)}` ({args.runs} runs, {ok_runs} exited 0)", "",
        "Wall time is what the target is about; CPU time (user + system) is shown because it "
        "hardly depends on the load other work puts on the machine.", "",
        "| command | median wall s | min wall s | max wall s | median CPU s |",
        "|---|---|---|---|---|",
        _row("ocplan solve (trivial)", ocplan_walls, ocplan_cpu),
        _row("python -c pass", floor_walls, floor_cpu),
        _row("python -c 'import click'", click_walls, click_cpu), "",
        f"- target: median <= {TARGET_S} s: "
        f"{'MET' if med <= TARGET_S and ok_runs == args.runs else 'NOT MET'}"
        + ("" if ok_runs == args.runs else f" ({args.runs - ok_runs} runs did not exit 0)"),
        f"- heavy modules imported by an in-process solve: "
        + (f"{heavy if heavy else 'none'} (of {probe.get('modules')} modules; solve exit "
           f"{probe.get('exit')})" if heavy is not None else f"probe failed: {probe}"),
        "", "Largest top-level imports (`-X importtime`, cumulative):", "",
        "| module | ms |", "|---|---|",
    ] + [f"| {name} | {us / 1000:.1f} |" for us, name in top]
    harness.write_report(lines, args.out)
    return 0 if (med <= TARGET_S and not heavy and ok_runs == args.runs) else 1


if __name__ == "__main__":
    sys.exit(main())
