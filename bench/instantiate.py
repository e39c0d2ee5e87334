#!/usr/bin/env python3
"""Instantiation speed on the largest tasks.

Times ``ocplan instantiate PROBLEM --domain D`` as a whole process (median
of --repeat runs) and reads the facts, operators and the seconds it reports
itself.  Tasks: the paper's pick/place problems in domains/{oc,hybrid,bidot}/
when present, generated stacking problems (--stacking-blocks), and the largest (last) problem of every IPC domain (all 98
with --all-ipc).  Fast Downward's translator (also Python) is timed on the
same tasks for reference.  Target: about 20,000 reachable ground operators in
at most 1 s, whole process.

    python bench/instantiate.py [--repeat 3] [--all-ipc] [--no-fd]
"""
from __future__ import annotations

import argparse
import datetime as _dt
import re
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import harness  # noqa: E402

TARGET_OPS = 20_000
TARGET_S = 1.0


@dataclass
class Task:
    name: str
    domain: Path
    problem: Path


def paper_tasks() -> list[Task]:
    out = []
    for enc in ("oc", "hybrid", "bidot"):
        d = harness.REPO_DIR / "domains" / enc
        dom = d / "domain.pddl"
        if not dom.exists():
            continue
        for prob in sorted(d.glob("*.pddl")):
            if prob.name != "domain.pddl":
                out.append(Task(f"{enc}/{prob.stem}", dom, prob))
    return out


def stacking_tasks(blocks: list[int], workdir: Path) -> list[Task]:
    """Generated stacking problems (``ocplan generate stacking``), both encodings, seed 1."""
    out = []
    for n in blocks:
        gen = workdir / f"stacking-b{n}"
        m = harness.run_measured([str(harness.OCPLAN), "generate", "stacking", "--blocks", str(n),
                                  "--seed", "1", "--encoding", "both", "--out", str(gen)],
                                 workdir, 60.0)
        if m.returncode != 0:
            print(f"note: ocplan generate stacking --blocks {n} failed: "
                  f"{(m.stderr.strip().splitlines() or ['?'])[-1][:100]}", file=sys.stderr)
            continue
        for enc in ("oc", "hybrid"):
            for prob in sorted((gen / enc).glob("*.pddl")):
                if prob.name != "domain.pddl":
                    out.append(Task(f"stacking/{enc}/{prob.stem}", gen / enc / "domain.pddl",
                                    prob))
    return out


def ipc_tasks(all_problems: bool) -> list[Task]:
    probs = harness.ipc_problems()
    if not all_problems:
        last = {}
        for p in probs:
            last[p.domain_name] = p       # sorted: the last one is the largest
        probs = list(last.values())
    return [Task(f"ipc/{p.key}", p.domain_file, p.problem_file) for p in probs]


def time_ocplan(task: Task, repeat: int, tmp: Path) -> dict:
    walls, cpus, info = [], [], {}
    for _ in range(repeat):
        m = harness.run_measured([str(harness.OCPLAN), "instantiate", str(task.problem),
                                  "--domain", str(task.domain)], tmp, 120.0)
        if m.returncode != 0:
            return {"error": (m.stderr.strip().splitlines() or ["?"])[-1][:100]}
        walls.append(m.wall_s)
        cpus.append(m.cpu_s)
        for key in ("facts", "operators", "seconds"):
            hit = re.search(rf"^{key}[^:\n]*:\s*([\d.]+)", m.stdout, re.M)  # "seconds (..):"
            if hit:
                info[key] = float(hit.group(1))
        info["rss"] = m.peak_rss_mb
    info["wall"] = harness.median(walls)
    info["cpu"] = harness.median(cpus)
    return info


def time_fd_translate(task: Task, tmp: Path) -> dict:
    m = harness.run_measured([str(harness.PYTHON), str(harness.FAST_DOWNWARD), "--translate",
                              str(task.domain), str(task.problem)], tmp, 120.0)
    if m.returncode != 0:
        return {"error": f"exit {m.returncode}"}
    ops = re.findall(r"Translator operators: (\d+)", m.stdout)
    return {"wall": m.wall_s, "operators": int(ops[-1]) if ops else None}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="ocplan instantiation speed")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--all-ipc", action="store_true", help="all 98 IPC problems")
    ap.add_argument("--no-fd", action="store_true", help="skip Fast Downward's translator")
    ap.add_argument("--stacking-blocks", default="5",
                    help="also generated stacking problems with these block counts, e.g. 4,5,6 "
                         "('' for none; oc with 5 blocks has about 28,000 operators)")
    ap.add_argument("--out", default=str(harness.BENCH_DIR / "results" / "instantiate.md"))
    args = ap.parse_args(argv)
    harness.exit_on_sigterm()

    rows = []
    with tempfile.TemporaryDirectory(prefix="ocplan-inst-") as tmp:
        blocks = [int(b) for b in args.stacking_blocks.split(",") if b.strip()]
        tasks = paper_tasks() + stacking_tasks(blocks, Path(tmp)) + ipc_tasks(args.all_ipc)
        for t in tasks:
            oc = time_ocplan(t, args.repeat, Path(tmp))
            fd = {} if args.no_fd or not harness.fd_available() else \
                time_fd_translate(t, Path(tmp))
            rows.append((t, oc, fd))
            print(f"{t.name:36s} ops {oc.get('operators', '-')!s:>8} wall "
                  f"{oc.get('wall', float('nan')):6.3f} s  fd {fd.get('wall', float('nan')):6.3f} s"
                  + (f"  ERROR {oc['error']}" if "error" in oc else ""), flush=True)

    rows.sort(key=lambda r: -(r[1].get("operators") or 0))
    lines = ["# Instantiation speed", "",
             f"- date: {_dt.datetime.now(_dt.timezone.utc):%Y-%m-%d %H:%M UTC}",
             f"- machine: {harness.machine_note()}",
             f"- ocplan: `ocplan instantiate PROBLEM --domain D`, whole-process wall time, median "
             f"of {args.repeat}; 'internal s' is what the command reports (parse + instantiate)",
             f"- stacking/: `ocplan generate stacking --blocks N --seed 1 --encoding both` "
             f"(N = {args.stacking_blocks or 'none'})",
             "- Fast Downward: `fast-downward.py --translate` (one run; its operator count "
             "is after its own simplifications, so it can differ)", "",
             "- CPU s = user + system CPU time of the process (hardly affected by other load)",
             "",
             "| task | facts | operators | internal s | wall s | CPU s | wall s per 20k ops "
             "| peak RSS MB | FD translate s | FD operators |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    verdicts = []
    for t, oc, fd in rows:
        if "error" in oc:
            lines.append(f"| {t.name} | error: {oc['error']} | | | | | | | | |")
            continue
        ops = oc.get("operators") or 0
        per20k = oc["wall"] / ops * TARGET_OPS if ops else None
        lines.append(f"| {t.name} | {oc.get('facts', 0):.0f} | {ops:.0f} | "
                     f"{oc.get('seconds', 0):.3f} | {oc['wall']:.3f} | {oc['cpu']:.3f} | "
                     f"{'-' if per20k is None else f'{per20k:.2f}'} | {oc.get('rss', 0):.0f} | "
                     f"{fd.get('wall', float('nan')):.3f} | {fd.get('operators', '-')} |")
        if ops >= 0.5 * TARGET_OPS:
            verdicts.append((t.name, ops, oc["wall"], oc["cpu"]))
    lines.append("")
    if verdicts:
        for name, ops, wall, cpu in verdicts:
            per20k = wall / ops * TARGET_OPS
            lines.append(f"- {name}: {ops:.0f} operators in {wall:.3f} s whole-process "
                         f"({cpu:.3f} s CPU) "
                         f"(target: ~{TARGET_OPS} operators in <= {TARGET_S:g} s): "
                         f"{'MET' if wall <= TARGET_S else 'NOT MET'}; "
                         f"{per20k:.2f} s per 20,000 operators")
    else:
        lines.append(f"- no task with >= {0.5 * TARGET_OPS:.0f} operators found")
    print()
    harness.write_report(lines, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
