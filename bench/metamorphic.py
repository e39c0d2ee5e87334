"""The metamorphic benchmark: ``ocplan solve --optimal`` on tasks written other ways.

    python bench/metamorphic.py [--tasks paper|ipc] [--match TEXT] [--runs 1] [--time-limit 120] [--out FILE]

For each task (the paper's 16-step problems in oc and hybrid, or ``--tasks
ipc`` for a few small IPC problems) and each rewriting of ``bench/variants.py``
that keeps it (renamed, shuffled, untyped, one type, tables as blocks,
constants, all), three whole processes, interleaved so that they see the same
load: ``ocplan solve --optimal``, ``ocplan solve --search astar --heuristic
blind`` and Fast Downward's ``astar(blind())``.  Reported per variant: the
optimal cost of each (they must agree), the wall times (medians of ``--runs``),
and the ratios the issue names: the variant's ``--optimal`` time over the
shipped writing's (target <= 2), over plain blind A* on the variant (<= 1.5) and
over Fast Downward's blind A* (<= 1.0 on paper-16).
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from harness import fast_downward_script, fd_log_figures, timed, write_report  # noqa: E402
from variants import VARIANTS, variant_texts  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
PYTHON = sys.executable
TASKS = {
    "paper": [("oc paper-16", "domains/oc/domain.pddl", "domains/oc/paper-16.pddl"),
              ("hybrid paper-16", "domains/hybrid/domain.pddl", "domains/hybrid/paper-16.pddl")],
    "ipc": [(f"{d} {p}", f"tests/data/ipc/{d}/domain.pddl", f"tests/data/ipc/{d}/{p}.pddl")
            for d, p in (("gripper", "p02"), ("logistics00", "p02"), ("depot", "p01"), ("blocks", "p04"),
                         ("miconic", "p03"))],
}
#: Rewritings that keep only some tasks (see bench/variants.py).
ONLY = {"one_type": ("oc ",), "tables_are_blocks": ("oc ", "hybrid ")}


def _ocplan(domain: Path, problem: Path, extra: list[str], limit: float) -> dict:
    cmd = [PYTHON, "-m", "ocplan", "solve", str(problem), "--domain", str(domain), "--json",
           "--time-limit", str(limit), *extra]
    wall, user, proc = timed(cmd, str(ROOT), timeout_s=limit + 30)
    try:
        data = json.loads(proc.stdout)
    except (json.JSONDecodeError, TypeError):
        return {"wall": wall, "cost": None, "error": (proc.stderr or "")[-300:]}
    stats = data.get("statistics", {})
    return {"wall": wall, "cost": data.get("cost") if data.get("optimal") else None,
            "expanded": stats.get("expanded"), "operators": stats.get("operators"),
            # no symmetry_group: the quick blind look ended it before symmetry was built
            "group": stats.get("symmetry_group", "-"),
            "phase": (data.get("config") or {}).get("phase")}


def _fast_downward(domain: Path, problem: Path, limit: float) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        wall, user, proc = timed([PYTHON, str(fast_downward_script()), str(domain), str(problem),
                                  "--search", "astar(blind())"], tmp, timeout_s=limit)
    fig = fd_log_figures(proc.stdout or "")
    return {"wall": wall, "cost": fig["cost"], "expanded": fig["expanded"]}


def _median(rows: list[dict], key: str):
    values = [r[key] for r in rows if r.get(key) is not None]
    return statistics.median(values) if values else None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", choices=sorted(TASKS), default="paper")
    ap.add_argument("--variants", default=",".join(["shipped", *VARIANTS]),
                    help="comma-separated (shipped is the task as written)")
    ap.add_argument("--match", default="", help="only the tasks whose label contains this (e.g. hybrid)")
    ap.add_argument("--runs", type=int, default=1)
    ap.add_argument("--time-limit", type=float, default=120.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    chosen = [v for v in args.variants.split(",") if v]
    lines = [f"# Metamorphic benchmark ({args.tasks}): medians of {args.runs} run(s), "
             f"time limit {args.time_limit} s", "", f"load average at start: {os.getloadavg()[0]:.2f}", "",
             "| task | writing | optimal cost: --optimal / blind / FD | --optimal s | blind A* s | FD blind s "
             "| x shipped | x blind | x FD | operators | group | phase |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    worst = {"shipped": 0.0, "blind": 0.0, "fd": 0.0}
    with tempfile.TemporaryDirectory() as tmp:
        for label, dom_rel, prob_rel in TASKS[args.tasks]:
            if args.match not in label:
                continue
            base = None
            for variant in chosen:
                if variant in ONLY and not label.startswith(ONLY[variant]):
                    continue
                if variant == "shipped":
                    dom, prob = ROOT / dom_rel, ROOT / prob_rel
                else:
                    d, p = variant_texts((ROOT / dom_rel).read_text(), (ROOT / prob_rel).read_text(), variant,
                                         args.seed)
                    folder = Path(tmp) / label.replace(" ", "-") / variant
                    folder.mkdir(parents=True)
                    dom, prob = folder / "domain.pddl", folder / "problem.pddl"
                    dom.write_text(d)
                    prob.write_text(p)
                opt, blind, fd = [], [], []
                for _ in range(args.runs):
                    opt.append(_ocplan(dom, prob, ["--optimal"], args.time_limit))
                    blind.append(_ocplan(dom, prob, ["--search", "astar", "--heuristic", "blind"], args.time_limit))
                    fd.append(_fast_downward(dom, prob, args.time_limit))
                t_opt, t_blind, t_fd = (_median(r, "wall") for r in (opt, blind, fd))
                if variant == "shipped":
                    base = t_opt
                ratios = {"shipped": t_opt / base if base else None, "blind": t_opt / t_blind if t_blind else None,
                          "fd": t_opt / t_fd if t_fd else None}
                for key, value in ratios.items():
                    if value is not None:
                        worst[key] = max(worst[key], value)
                last = opt[-1]
                costs = f"{last.get('cost')} / {blind[-1].get('cost')} / {fd[-1].get('cost')}"
                fmt = lambda x: "-" if x is None else f"{x:.2f}"  # noqa: E731
                lines.append(f"| {label} | {variant} | {costs} | {fmt(t_opt)} | {fmt(t_blind)} | {fmt(t_fd)} "
                             f"| {fmt(ratios['shipped'])} | {fmt(ratios['blind'])} | {fmt(ratios['fd'])} "
                             f"| {last.get('operators')} | {last.get('group')} | {last.get('phase')} |")
                print(lines[-1], flush=True)
    lines += ["", f"worst ratios: variant/shipped {worst['shipped']:.2f} (target <= 2), "
                  f"--optimal/blind A* {worst['blind']:.2f} (<= 1.5), --optimal/FD blind {worst['fd']:.2f} "
                  "(<= 1.0 on paper-16)"]
    write_report(lines, args.out)


if __name__ == "__main__":
    main()
