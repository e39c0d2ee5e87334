#!/usr/bin/env python3
"""Run planners on the IPC benchmark set and write results.csv and summary.md.

Every run is one subprocess with a wall-time limit (default 20 s), timed as
a whole process; runs are sequential.  Every plan found is checked by an
independent validator: bench/plancheck.py always, and ``ocplan validate``
when that command exists.

    python bench/run_ipc.py                                 # all default configs, all 98 problems
    python bench/run_ipc.py --configs ocplan-default,fd-lazy-hff --domains blocks,gripper
    python bench/run_ipc.py --configs ocplan:astar:hmax --problems p01,p02 --limit 5
    python bench/run_ipc.py --summary-only --out bench/results/ipc   # re-summarise a CSV

See bench/README.md.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import harness  # noqa: E402
import plancheck  # noqa: E402

FIELDS = harness.BASE_FIELDS + ["valid_plancheck", "valid_ocplan"] + harness.RUN_FIELDS
median_runs = harness.median_runs
read_rows = harness.read_rows
solved = harness.solved
wall = harness.wall
wall_ratios = harness.wall_ratios


# --------------------------------------------------------------------------- running

def run_one(cfg: harness.Config, prob: harness.Problem, time_limit: float, grace: float,
            env: dict[str, str], plans_dir: Path, use_ocplan_validate: bool,
            run: int = 1, plan_suffix: str = "") -> dict:
    """One run (harness.run_one) with this script's plan checks."""
    def check(row: dict, plan: Path, p: harness.Problem) -> None:
        row["valid_plancheck"] = row["valid_ocplan"] = ""
        _validate(row, plan, p, use_ocplan_validate)
    return harness.run_one(cfg, prob, time_limit, grace, env, plans_dir, check, run)


def _validate(row: dict, plan: Path, prob: harness.Problem, use_ocplan_validate: bool) -> None:
    """Fill plan_length, cost (if missing) and the validity columns."""
    try:
        steps = plancheck.read_plan(plan.read_text())
        row["plan_length"] = len(steps)
    except plancheck.CheckError as e:
        row["note"] = (row["note"] + f"; unreadable plan: {e}").lstrip("; ")
    verdicts = []
    ok, reason = harness.validate_with_plancheck(plan, prob.domain_file, prob.problem_file)
    row["valid_plancheck"] = {True: "yes", False: "no", None: "unchecked"}[ok]
    if ok is not None:
        verdicts.append(ok)
    if ok is False or ok is None:
        row["note"] = (row["note"] + f"; plancheck: {reason}").lstrip("; ")
    if ok is True and row["cost"] == "":
        v = plancheck.check_files(prob.domain_file, prob.problem_file, plan)
        row["cost"] = v.cost
    if use_ocplan_validate:
        ok2, reason2 = harness.validate_with_ocplan(plan, prob.domain_file, prob.problem_file)
        row["valid_ocplan"] = {True: "yes", False: "no", None: "unchecked"}[ok2]
        if ok2 is not None:
            verdicts.append(ok2)
        if ok2 is False or ok2 is None:
            row["note"] = (row["note"] + f"; ocplan validate: {reason2}").lstrip("; ")
    if not verdicts:
        row["valid"] = "unchecked"
    elif all(verdicts):
        row["valid"] = "yes"
    elif not any(verdicts):
        row["valid"] = "no"
    else:
        row["valid"] = "disagree"


# --------------------------------------------------------------------------- summary

_f = harness.fmt


def slow_for_pyperplan(by: dict, problems: list[tuple[str, str]]) -> list[tuple[str, str]]:
    """The problems pyperplan's GBFS+hFF solves and needs >= 1 s for (target (c))."""
    return [(d, p) for d, p in problems
            if solved(by.get(("pyperplan-gbfs-hff", d, p)))
            and wall(by[("pyperplan-gbfs-hff", d, p)]) >= 1.0]


def summarize(rows: list[dict], n_problems: int, header: list[str]) -> tuple[str, list[str]]:
    """Markdown summary and the headline lines (also printed to stdout).  With
    repeated runs, every table uses the run of median wall time
    (``median_runs``)."""
    all_runs = rows
    rows = median_runs(rows)
    configs = list(dict.fromkeys(r["config"] for r in rows))
    by = {(r["config"], r["domain"], r["problem"]): r for r in rows}
    problems = sorted({(r["domain"], r["problem"]) for r in rows})
    md = list(header)

    md += ["", "## Per configuration", ""] + harness.config_table(rows, configs)
    md += ["", "## Coverage per domain (solved problems)", ""] + \
        harness.coverage_table(by, configs, problems)

    # ---- headline ratios
    head: list[str] = []

    def coverage(c: str) -> tuple[int, int, int, int]:
        rs = [r for r in rows if r["config"] == c]
        sol = [r for r in rs if solved(r)]
        return (len(sol), len(rs), sum(r["valid"] == "yes" for r in sol),
                sum(r["valid"] in ("no", "disagree", "no-plan-file") for r in sol))

    if "ocplan-default" in configs:
        s, n, v, bad = coverage("ocplan-default")
        ok = s >= 95 and bad == 0 and v == s
        verdict = ("MET" if ok else "NOT MET") if n >= n_problems else \
            f"partial run, {n} of {n_problems} problems"
        head.append(f"(a) ocplan default coverage: {s}/{n} solved, {v} valid, {bad} invalid "
                    f"(target >= 95/98, every plan valid): {verdict}")
    if "ocplan-astar-lmcut" in configs:
        s, n, v, bad = coverage("ocplan-astar-lmcut")
        line = f"(b) A*+LM-cut coverage: ocplan {s}/{n} ({v} valid, {bad} invalid)"
        if "fd-astar-lmcut" in configs:
            s2, n2, v2, _ = coverage("fd-astar-lmcut")
            line += f", Fast Downward {s2}/{n2} (issue: FD 68)"
        head.append(line)

    def ratio_block(num: str, den: str, subset: list[tuple[str, str]], label: str) -> str | None:
        ratios, unsolved = wall_ratios(by, num, den, subset)
        if not ratios:
            return None
        extra = f", {unsolved} of them unsolved by {num} (counted at their wall time)" \
            if unsolved else ""
        return (f"{label}: median {num} / {den} wall = {harness.median(ratios):.3f} "
                f"over {len(ratios)} problems (min {ratios[0]:.3f}, max {ratios[-1]:.3f}{extra})")

    if "pyperplan-gbfs-hff" in configs:
        slow = slow_for_pyperplan(by, problems)
        head.append(f"(c) problems where pyperplan GBFS+hFF solves and needs >= 1 s: {len(slow)}")
        for num, den, label, target in [
                ("ocplan-gbfs-hff", "pyperplan-gbfs-hff", "    ocplan GBFS+hFF vs pyperplan",
                 " (target <= 0.1)"),
                ("ocplan-default", "pyperplan-gbfs-hff", "    ocplan default vs pyperplan", ""),
                ("ocplan-gbfs-hff", "fd-lazy-hff", "    ocplan GBFS+hFF vs FD lazy", ""),
                ("ocplan-default", "fd-lazy-hff", "    ocplan default vs FD lazy", ""),
                ("pyperplan-gbfs-hff", "fd-lazy-hff", "    pyperplan vs FD lazy",
                 " (issue: 4x-35x)")]:
            if num in configs and den in configs:
                line = ratio_block(num, den, slow, label)
                if line:
                    met = ""
                    if target and num == "ocplan-gbfs-hff":
                        val = float(line.split("= ")[1].split()[0])
                        met = ": MET" if val <= 0.1 else ": NOT MET"
                    head.append(line + target + met)
                    if target and num == "ocplan-gbfs-hff":
                        head += _per_run_ratios(all_runs, num, den)
        if slow:
            md += ["", "## Problems where pyperplan GBFS+hFF needs >= 1 s (wall seconds)", "",
                   "| problem | " + " | ".join(c for c in configs) + " |",
                   "|---|" + "---|" * len(configs)]
            for d, p in slow:
                cells = []
                for c in configs:
                    r = by.get((c, d, p))
                    cells.append("-" if r is None else
                                 (f"{wall(r):.2f}" if solved(r) else f"{r['status']}"))
                md.append(f"| {d}/{p} | " + " | ".join(cells) + " |")
    # whole-set ratios against FD, on problems both solve
    for num, den in [("ocplan-default", "fd-lazy-hff"), ("ocplan-astar-lmcut", "fd-astar-lmcut")]:
        if num in configs and den in configs:
            both = [(d, p) for d, p in problems
                    if solved(by.get((num, d, p))) and solved(by.get((den, d, p)))]
            line = ratio_block(num, den, both, "    all problems both solve")
            if line:
                head.append(line)

    # a proven-unsolvable claim next to a valid plan of another planner is a soundness bug
    wrong = [(c, d, p) for c in configs for d, p in problems
             if (by.get((c, d, p)) or {}).get("status") == "unsolvable"
             and any(solved(by.get((c2, d, p))) and by[(c2, d, p)]["valid"] == "yes"
                     for c2 in configs)]
    if wrong:
        head.append(f"(!) {len(wrong)} 'unsolvable' verdicts contradicted by a valid plan of "
                    "another configuration: " + ", ".join(f"{c} {d}/{p}" for c, d, p in wrong))

    md += ["", "## Headline figures", ""] + [f"- {h.strip()}" for h in head]

    # ---- weak spots of ocplan
    ocfgs = [c for c in configs if c.startswith("ocplan")]
    if ocfgs:
        md += ["", "## Where ocplan is weak", "",
               "Unsolved runs, and solved runs taking >= 2 s or >= 5x the Fast Downward "
               "counterpart (lazy hFF for satisficing configs, A*+LM-cut for A*).", "",
               "| config | problem | status | wall s | expansions | operators | inst s "
               "| search s | FD wall s | note |", "|---|---|---|---|---|---|---|---|---|---|"]
        for c in ocfgs:
            fd = "fd-astar-lmcut" if "astar" in c else "fd-lazy-hff"
            for d, p in problems:
                r = by.get((c, d, p))
                if r is None:
                    continue
                f = by.get((fd, d, p))
                fd_wall = wall(f) if solved(f) else None
                slow = solved(r) and (wall(r) >= 2.0 or
                                      (fd_wall is not None and wall(r) >= 5 * fd_wall))
                if not solved(r) or slow or r["valid"] not in ("yes", ""):
                    fd_cell = "-" if f is None else (
                        f"{fd_wall:.2f}" if fd_wall is not None else f["status"])
                    md.append(f"| {c} | {d}/{p} | {r['status']}"
                              f"{'' if r['valid'] in ('yes', '') else ' (valid: ' + r['valid'] + ')'}"
                              f" | {wall(r):.2f} | {r['expansions'] or '-'} | "
                              f"{r['operators'] or '-'} | {r['instantiate_s'] or '-'} | "
                              f"{r['search_s'] or '-'} | {fd_cell} | {r['note'][:80]} |")
    return "\n".join(md) + "\n", head


def _per_run_ratios(rows: list[dict], num: str, den: str) -> list[str]:
    """With repeats: the headline ratio of each run k on its own (its own
    problem set: where ``den``, pyperplan, needed >= 1 s in that run)."""
    runs = sorted({int(r.get("run") or 1) for r in rows})
    if len(runs) < 2:
        return []
    cells = []
    for k in runs:
        by = {(r["config"], r["domain"], r["problem"]): r for r in rows
              if int(r.get("run") or 1) == k}
        problems = sorted({(d, p) for _c, d, p in by})
        ratios, _ = wall_ratios(by, num, den, slow_for_pyperplan(by, problems))
        if ratios:
            seed = next(iter(by.values())).get("hashseed") or "inherited"
            cells.append(f"run {k} (PYTHONHASHSEED {seed}): {harness.median(ratios):.3f} "
                         f"over {len(ratios)}")
    return ["        each run alone: " + "; ".join(cells)] if cells else []


def revalidate(out: Path, ipc_dir: Path, n_total: int, want_ocplan: bool) -> int:
    """Re-check the stored plans of a finished (or running) benchmark."""
    csv_path = out / "results.csv"
    rows = read_rows(csv_path)
    if not rows:
        print(f"error: no results in {csv_path}", file=sys.stderr)
        return 2
    use_val = want_ocplan and harness.ocplan_validate_available()
    index = {p.key: p for p in harness.ipc_problems(ipc_dir)}
    checked = 0
    for r in rows:
        if r["status"] != "solved":
            continue
        plan = out / "plans" / r["config"] / \
            f"{r['domain']}-{r['problem']}{harness.plan_suffix(int(r.get('run') or 1))}.plan"
        prob = index.get(f"{r['domain']}/{r['problem']}")
        if prob is None or not plan.exists():
            continue
        r["note"] = "; ".join(part for part in r["note"].split("; ")
                              if not part.startswith(("plancheck:", "ocplan validate:")))
        r["valid_plancheck"] = r["valid_ocplan"] = ""
        _validate(r, plan, prob, use_val)
        checked += 1
    harness.write_rows(csv_path, rows, FIELDS)
    header_path = out / "header.md"
    header = header_path.read_text().splitlines() if header_path.exists() else \
        ["# IPC benchmark summary"]
    validators = "bench/plancheck.py" + (" and `ocplan validate`" if use_val else " only")
    header = [h for h in header if not h.startswith("- plan validation:")]
    header.append(f"- plan validation: {validators} (re-checked after the runs, "
                  f"{_dt.datetime.now(_dt.timezone.utc):%H:%M UTC})")
    header_path.write_text("\n".join(header) + "\n")
    text, head = summarize(rows, n_total, header)
    (out / "summary.md").write_text(text)
    print(f"re-checked {checked} plans with {validators}")
    print("\n".join(head))
    return 0


# --------------------------------------------------------------------------- main

def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--configs", default=",".join(harness.DEFAULT_CONFIGS),
                    help="comma-separated: " + ", ".join(harness.builtin_configs()) +
                         ", or ocplan:SEARCH:HEURISTIC (default: %(default)s)")
    ap.add_argument("--domains", help="comma-separated domain names (default: all)")
    ap.add_argument("--problems", help="comma-separated problem names, e.g. p01,p02")
    ap.add_argument("--first", type=int, help="only the first N problems of each domain")
    ap.add_argument("--limit", "--time-limit", dest="time_limit", type=float, default=20.0,
                    help="wall-time limit per run in seconds (default 20)")
    ap.add_argument("--grace", type=float, default=1.0,
                    help="extra seconds before the hard kill (planners get --limit as their own "
                         "limit; a run finishing after --limit counts as a timeout)")
    ap.add_argument("--out", default=str(harness.BENCH_DIR / "results" / "ipc"),
                    help="output directory (default bench/results/ipc)")
    ap.add_argument("--resume", action="store_true",
                    help="keep DIR/results.csv and skip runs already in it")
    ap.add_argument("--hashseed", help="set PYTHONHASHSEED for every run (default: inherit; "
                                       "with --repeat, run k gets k-1)")
    ap.add_argument("--repeat", type=int, default=1,
                    help="runs per configuration and problem; the tables use the run of median "
                         "wall time.  Without --hashseed run k has PYTHONHASHSEED=k-1, so the "
                         "repeats also sample the hash seed that Python planners' times "
                         "depend on (default 1)")
    ap.add_argument("--no-ocplan-validate", action="store_true",
                    help="do not use `ocplan validate` even when it exists")
    ap.add_argument("--summary-only", action="store_true",
                    help="only rewrite DIR/summary.md from DIR/results.csv")
    ap.add_argument("--revalidate", action="store_true",
                    help="re-check every stored plan of DIR (DIR/plans) with the validators "
                         "available now, update DIR/results.csv and the summary")
    ap.add_argument("--ipc-dir", default=str(harness.IPC_DIR))
    args = ap.parse_args(argv)
    if args.repeat < 1:
        ap.error("--repeat must be at least 1")
    harness.exit_on_sigterm()

    out = Path(args.out)
    csv_path = out / "results.csv"
    all_problems = harness.ipc_problems(Path(args.ipc_dir))
    n_total = len(all_problems)

    if args.revalidate:
        return revalidate(out, Path(args.ipc_dir), n_total, not args.no_ocplan_validate)

    if args.summary_only:
        rows = read_rows(csv_path)
        if not rows:
            print(f"error: no results in {csv_path}", file=sys.stderr)
            return 2
        header_path = out / "header.md"
        header = header_path.read_text().splitlines() if header_path.exists() else \
            ["# IPC benchmark summary"]
        text, head = summarize(rows, n_total, header)
        (out / "summary.md").write_text(text)
        print("\n".join(head))
        return 0

    try:
        configs = [harness.resolve_config(s.strip()) for s in args.configs.split(",") if s.strip()]
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    for cfg in configs:
        ok, where = cfg.available()
        if not ok:
            print(f"error: {cfg.name}: {where} not found", file=sys.stderr)
            return 2
    try:
        problems = harness.select_problems(all_problems, args.domains, args.problems, args.first)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2

    out.mkdir(parents=True, exist_ok=True)
    use_val = not args.no_ocplan_validate and harness.ocplan_validate_available()
    validators = "bench/plancheck.py" + (" and `ocplan validate`" if use_val else
                                         " only (`ocplan validate` not available)")
    started = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    header = ["# IPC benchmark summary", "",
              f"- started: {started}",
              f"- machine: {harness.machine_note()} (shared with other work: timings are noisy, "
              f"read medians and ratios)",
              f"- wall-time limit per run: {args.time_limit:g} s (hard kill after "
              f"{args.time_limit + args.grace:g} s); whole-process wall time, sequential runs",
              f"- problems: {len(problems)} of {n_total}; configurations: "
              + ", ".join(f"`{c.name}` ({c.description})" for c in configs),
              f"- plan validation: {validators}",
              "- PYTHONHASHSEED: " + (args.hashseed if args.hashseed is not None else
                                        "0, 1, ... per repeat" if args.repeat > 1 else
                                        "inherited"),
              f"- runs per configuration and problem: {args.repeat}"
              + (" (tables: the run of median wall time)" if args.repeat > 1 else ""),
              f"- ocplan code: {harness.code_version()} at start"]
    (out / "header.md").write_text("\n".join(header) + "\n")

    def check(row: dict, plan: Path, prob: harness.Problem) -> None:
        _validate(row, plan, prob, use_val)

    harness.run_all(configs, problems, out, FIELDS, check, args.time_limit, args.grace,
                    args.repeat, args.hashseed, args.resume)

    rows = read_rows(csv_path)
    text, head = summarize(rows, n_total, header)
    (out / "summary.md").write_text(text)
    print()
    print("\n".join(head))
    print(f"\nwrote {csv_path} and {out / 'summary.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
