#!/usr/bin/env python3
"""Run planners on the ADL benchmark set and write results.csv and summary.md.

Every run is one subprocess with a wall-time limit (default 20 s), timed as a
whole process; runs are sequential, the configurations back to back per
problem.  Every plan found is checked by ``ocplan validate`` (exit code 0, right after
the run) and by unified-planning's PlanValidator (bench/upcheck.py, after all
runs, one process per problem; 'n/a' where unified-planning cannot read the
domain, e.g. derived predicates).

    python bench/run_adl.py                                  # 5 configs, the 53 ADL problems
    python bench/run_adl.py --configs ocplan-default,fd-lazy-hff --domains trucks
    python bench/run_adl.py --dir /work/shared/benchmarks/sat --out bench/results/sat
    python bench/run_adl.py --summary-only                   # re-summarise DIR/results.csv

See bench/README.md.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import shlex
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import harness  # noqa: E402

CONFIGS = ["ocplan-default", "ocplan-optimal", "fd-lazy-hff", "fd-astar-blind", "fd-astar-hmax"]
OPTIMAL = ["ocplan-optimal", "fd-astar-blind", "fd-astar-hmax"]
FIELDS = harness.BASE_FIELDS + ["valid_ocplan", "valid_up", "cost_ocplan_validate", "cost_up",
                                "message_ocplan", "message_up"] + harness.RUN_FIELDS
UPCHECK = harness.BENCH_DIR / "upcheck.py"


# --------------------------------------------------------------------------- plan checks

def validate_with_up(domain: Path, problem: Path, plans: list[Path]
                     ) -> list[tuple[str, str, object]]:
    """bench/upcheck.py in the venv's Python, one process for all plans of a
    problem (reading the task is the slow part): per plan ("yes"/"no"/"n/a"/
    "unchecked", message, cost)."""
    fail = [("unchecked", "", None)] * len(plans)
    try:
        r = subprocess.run([str(harness.PYTHON), str(UPCHECK), str(domain), str(problem),
                            *map(str, plans)], capture_output=True, text=True,
                           timeout=120 + 30 * len(plans))
    except subprocess.TimeoutExpired:
        return [("unchecked", "upcheck timed out", None)] * len(plans)
    out = []
    for line in r.stdout.strip().splitlines():
        try:
            data = json.loads(line)
        except json.JSONDecodeError:
            continue
        verdict = {"valid": "yes", "invalid": "no", "n/a": "n/a"}.get(data.get("verdict"),
                                                                       "unchecked")
        out.append((verdict, str(data.get("message") or ""), data.get("cost")))
    if len(out) != len(plans):
        tail = (r.stderr.strip().splitlines() or [""])[-1]
        return [("unchecked", f"upcheck exit {r.returncode}: {tail[:200]}", None)
                if i >= len(out) else out[i] for i in range(len(fail))]
    return out


def plan_length(plan: Path) -> int:
    return sum(1 for line in plan.read_text(errors="replace").splitlines()
               if line.split(";", 1)[0].strip())


def plan_file_cost(plan: Path) -> int | float | None:
    """The ``; cost = N`` line Fast Downward (and ocplan) write."""
    for line in plan.read_text(errors="replace").splitlines():
        line = line.strip()
        if line.startswith(";") and "cost" in line and "=" in line:
            try:
                value = float(line.split("=", 1)[1].split()[0])
            except (ValueError, IndexError):
                continue
            return int(value) if value.is_integer() else value
    return None


def check_plan(row: dict, plan: Path, prob: harness.Problem) -> None:
    """During the runs: length, cost and ``ocplan validate`` of a solved run's
    plan; unified-planning comes after all runs (``up_pass``)."""
    row["plan_length"] = plan_length(plan)
    if row["cost"] == "":
        c = plan_file_cost(plan)
        row["cost"] = "" if c is None else c
    ok, reason, sym = harness.ocplan_validate_json(plan, prob.domain_file, prob.problem_file)
    row["valid_ocplan"] = {True: "yes", False: "no", None: "unchecked"}[ok]
    row["cost_ocplan_validate"] = "" if sym.get("cost") is None else sym["cost"]
    row["message_ocplan"] = "" if ok is True else reason
    if row["cost"] == "" and row["cost_ocplan_validate"] != "":
        row["cost"] = row["cost_ocplan_validate"]
    row["valid_up"] = "pending"
    _verdict(row)


def _verdict(row: dict) -> None:
    ok = {"yes": True, "no": False}.get(row.get("valid_ocplan", ""))
    up = {"yes": True, "no": False}.get(row.get("valid_up", ""))
    row["valid"] = harness.combine_verdicts([ok, up])
    row["note"] = "; ".join(part for part in row.get("note", "").split("; ")
                            if part and not part.startswith(("ocplan validate:",
                                                             "unified-planning:")))
    if row["valid"] != "yes":
        if row.get("message_ocplan"):
            harness.add_note(row, f"ocplan validate: {row['message_ocplan'][:120]}")
        if row.get("message_up") and row.get("valid_up") != "n/a":
            harness.add_note(row, f"unified-planning: {row['message_up'][:120]}")


def stored_plan(out: Path, r: dict) -> Path:
    return out / "plans" / r["config"] / \
        f"{r['domain']}-{r['problem']}{harness.plan_suffix(int(r.get('run') or 1))}.plan"


def up_pass(out: Path, rows: list[dict], problems: list[harness.Problem],
            only_pending: bool = True) -> None:
    """unified-planning's verdict on every stored plan (one process per problem),
    then the ``valid`` column again; rewrites OUT/results.csv."""
    index = {p.key: p for p in problems}
    groups: dict[str, list[dict]] = {}
    for r in rows:
        if r["status"] == "solved" and (r.get("valid_up") == "pending" or not only_pending) \
                and stored_plan(out, r).exists() and f"{r['domain']}/{r['problem']}" in index:
            groups.setdefault(f"{r['domain']}/{r['problem']}", []).append(r)
    for n, (key, rs) in enumerate(groups.items(), 1):
        prob = index[key]
        results = validate_with_up(prob.domain_file, prob.problem_file,
                                   [stored_plan(out, r) for r in rs])
        for r, (verdict, message, cost) in zip(rs, results):
            r["valid_up"] = verdict
            r["cost_up"] = "" if cost is None else cost
            r["message_up"] = "" if verdict == "yes" else message
            _verdict(r)
        print(f"[unified-planning {n}/{len(groups)}] {key}: "
              + ", ".join(f"{r['config']} {r['valid_up']}" for r in rs), flush=True)
    harness.write_rows(out / "results.csv", rows, FIELDS)


def revalidate(out: Path, problems: list[harness.Problem]) -> list[dict]:
    """Both validators again on every stored plan of OUT."""
    rows = harness.read_rows(out / "results.csv")
    index = {p.key: p for p in problems}
    for r in rows:
        prob = index.get(f"{r['domain']}/{r['problem']}")
        plan = stored_plan(out, r)
        if r["status"] != "solved" or prob is None or not plan.exists():
            continue
        for k in ("valid_ocplan", "valid_up", "message_ocplan", "message_up", "cost_up"):
            r[k] = ""
        check_plan(r, plan, prob)
    up_pass(out, rows, problems)
    return rows


# --------------------------------------------------------------------------- summary

def _cost(r: dict) -> float | None:
    """The plan's cost as the validators compute it (ocplan validate, then
    unified-planning), else as the planner reports it."""
    for k in ("cost_ocplan_validate", "cost_up", "cost"):
        v = r.get(k, "")
        if v not in ("", None):
            try:
                return float(v)
            except ValueError:
                pass
    return None


def _c(x: float | None) -> str:
    return "-" if x is None else (f"{x:g}")


def summarize(rows: list[dict], n_problems: int, header: list[str]) -> tuple[str, list[str]]:
    rows = harness.median_runs(rows)
    configs = list(dict.fromkeys(r["config"] for r in rows))
    by = {(r["config"], r["domain"], r["problem"]): r for r in rows}
    problems = sorted({(r["domain"], r["problem"]) for r in rows})
    solved = harness.solved
    md = list(header)
    md += ["", "## Per configuration", ""] + harness.config_table(rows, configs)
    md += ["", "## Coverage per domain (solved problems)", ""] + \
        harness.coverage_table(by, configs, problems)

    head: list[str] = []

    def cov(c: str) -> tuple[int, int]:
        rs = [r for r in rows if r["config"] == c]
        return sum(solved(r) for r in rs), len(rs)

    partial = len(problems) < n_problems
    # (a) coverage and validity
    if "ocplan-default" in configs:
        s, n = cov("ocplan-default")
        line = f"ocplan-default coverage: {s}/{n}"
        if "fd-lazy-hff" in configs:
            s2, n2 = cov("fd-lazy-hff")
            line += f"; fd-lazy-hff {s2}/{n2} (target: ocplan-default >= FD's)" + (
                "" if partial else (": MET" if s >= s2 else ": NOT MET"))
        head.append(line)
    sol_rows = [r for r in rows if solved(r)]
    invalid = [r for r in sol_rows if r["valid"] in harness.INVALID]
    unchecked = [r for r in sol_rows if r["valid"] not in harness.INVALID + ("yes",)]
    na_up = sum(r.get("valid_up") == "n/a" for r in sol_rows)
    head.append(f"invalid plans: {len(invalid)} of {len(sol_rows)} solved runs (must be 0)"
                + (f"; {len(unchecked)} unchecked by both validators" if unchecked else "")
                + f"; unified-planning 'n/a' on {na_up} plans (derived predicates)")

    # (b) speed against Fast Downward's lazy GBFS
    per_domain: list[str] = []
    if "ocplan-default" in configs and "fd-lazy-hff" in configs:
        both = [(d, p) for d, p in problems if solved(by.get(("ocplan-default", d, p)))
                and solved(by.get(("fd-lazy-hff", d, p)))]
        ratios, _ = harness.wall_ratios(by, "ocplan-default", "fd-lazy-hff", both)
        if ratios:
            med = harness.median(ratios)
            head.append(f"median wall ocplan-default / fd-lazy-hff = {med:.3f} over {len(ratios)}"
                        f" problems both solve (min {ratios[0]:.3f}, max {ratios[-1]:.3f}; "
                        f"target <= 0.5: {'MET' if med <= 0.5 else 'NOT MET'})")
            cpu = sorted(float(by[("ocplan-default", d, p)]["cpu_s"]) /
                         max(float(by[("fd-lazy-hff", d, p)]["cpu_s"]), 1e-3) for d, p in both
                         if by[("ocplan-default", d, p)].get("cpu_s")
                         and by[("fd-lazy-hff", d, p)].get("cpu_s"))
            if cpu:
                head.append(f"    the same with CPU time (user + system, steadier on a loaded "
                            f"machine): median {harness.median(cpu):.3f}")
        per_domain = ["", "## ocplan-default against fd-lazy-hff per domain", "",
                      "Problems both solve; wall seconds are medians over them.", "",
                      "| domain | both solve | median ratio | min | max | ocplan wall s "
                      "| FD wall s |", "|---|---|---|---|---|---|---|"]
        for d in sorted({d for d, _ in problems}):
            sub = [(dd, p) for dd, p in both if dd == d]
            rs, _ = harness.wall_ratios(by, "ocplan-default", "fd-lazy-hff", sub)
            if not rs:
                per_domain.append(f"| {d} | 0 | - | - | - | - | - |")
                continue
            ow = harness.median([harness.wall(by[("ocplan-default", d, p)]) for _, p in sub])
            fw = harness.median([harness.wall(by[("fd-lazy-hff", d, p)]) for _, p in sub])
            per_domain.append(f"| {d} | {len(rs)} | {harness.median(rs):.3f} | {rs[0]:.3f} | "
                              f"{rs[-1]:.3f} | {ow:.2f} | {fw:.2f} |")
    md += per_domain

    # (c) optimal planning
    opt = [c for c in OPTIMAL if c in configs]
    mismatches: list[str] = []
    if opt:
        head.append("optimal coverage: " + ", ".join(f"{c} {cov(c)[0]}/{cov(c)[1]}"
                                                     for c in opt))
        compared = 0
        for d, p in problems:
            costs = {c: _cost(by[(c, d, p)]) for c in opt if solved(by.get((c, d, p)))}
            costs = {c: v for c, v in costs.items() if v is not None}
            if len(costs) >= 2:
                compared += 1
                if len(set(costs.values())) > 1:
                    mismatches.append(f"{d}/{p}: " + ", ".join(f"{c} {_c(v)}"
                                                                for c, v in costs.items()))
        head.append(f"optimal costs: {compared} problems solved by >= 2 optimal configs, "
                    + ("all costs equal" if not mismatches else
                       f"**{len(mismatches)} MISMATCH(ES) (a bug)**: " + "; ".join(mismatches)))

    # a proven-unsolvable claim next to a valid plan is a soundness bug
    wrong = [(c, d, p) for c in configs for d, p in problems
             if (by.get((c, d, p)) or {}).get("status") == "unsolvable"
             and any(solved(by.get((c2, d, p))) and by[(c2, d, p)]["valid"] == "yes"
                     for c2 in configs)]
    if wrong:
        head.append(f"**{len(wrong)} 'unsolvable' verdicts contradicted by a valid plan**: "
                    + ", ".join(f"{c} {d}/{p}" for c, d, p in wrong))

    md[len(header):len(header)] = ["", "## Headline figures", ""] + \
        [f"- {h.strip()}" for h in head]

    # optimal costs side by side
    if opt:
        md += ["", "## Optimal configurations (cost of the plan; status when unsolved)", "",
               "| problem | " + " | ".join(opt) + " | equal |", "|---|" + "---|" * (len(opt) + 1)]
        for d, p in problems:
            cells, vals = [], set()
            for c in opt:
                r = by.get((c, d, p))
                if r is None:
                    cells.append("-")
                elif solved(r):
                    v = _cost(r)
                    vals.add(v)
                    cells.append(f"{_c(v)} ({harness.wall(r):.1f} s)")
                else:
                    cells.append(r["status"])
            eq = "-" if len(vals) < 2 and sum(c[0].isdigit() for c in cells) < 2 else \
                ("yes" if len(vals) == 1 else "**NO**")
            md.append(f"| {d}/{p} | " + " | ".join(cells) + f" | {eq} |")

    # failures of ocplan where Fast Downward succeeds
    pairs = [("ocplan-default", ["fd-lazy-hff"]), ("ocplan-optimal", ["fd-astar-blind",
                                                                      "fd-astar-hmax"])]
    lines = []
    for oc, fds in pairs:
        if oc not in configs:
            continue
        for d, p in problems:
            r = by.get((oc, d, p))
            if r is None or solved(r):
                continue
            fd_cells = [f"{f} {harness.wall(by[(f, d, p)]):.2f} s" for f in fds
                        if f in configs and solved(by.get((f, d, p)))]
            other = [f"{f} {by[(f, d, p)]['status']}" for f in fds
                     if f in configs and by.get((f, d, p)) and not solved(by[(f, d, p)])]
            lines.append(f"| {oc} | {d}/{p} | {r['status']} | {harness.wall(r):.2f} | "
                         f"{r['operators'] or '-'} | {', '.join(fd_cells + other) or '-'} | "
                         f"{r['note'][:80]} |")
    md += ["", "## Problems ocplan does not solve", "",
           "| config | problem | status | wall s | operators | Fast Downward | note |",
           "|---|---|---|---|---|---|---|"] + (lines or ["| - | none | | | | | |"])

    # plans failing a validator
    bad = [r for r in sol_rows if r.get("valid_ocplan") not in ("yes",)
           or r.get("valid_up") not in ("yes", "n/a", "pending")]
    pending = sum(r.get("valid_up") == "pending" for r in sol_rows)
    md += ["", "## Plans not accepted by a validator", ""]
    if pending:
        md += [f"{pending} plans still wait for unified-planning (`--revalidate` checks "
               "them).", ""]
    if bad:
        md += ["| config | problem | ocplan validate | unified-planning | messages |",
               "|---|---|---|---|---|"]
        for r in bad:
            msg = "; ".join(m for m in (r.get("message_ocplan"), r.get("message_up")) if m)
            md.append(f"| {r['config']} | {r['domain']}/{r['problem']} | {r['valid_ocplan']} "
                      f"| {r['valid_up']} | {msg[:200]} |")
    else:
        md.append("None" + (" so far" if pending else "") + ": every plan found passed "
                  "`ocplan validate`, and unified-planning's PlanValidator wherever it can "
                  "read the domain.")

    # the two validators' costs
    cost_diff = [r for r in sol_rows if r.get("cost_ocplan_validate") not in ("", None)
                 and r.get("cost_up") not in ("", None)
                 and float(r["cost_ocplan_validate"]) != float(r["cost_up"])]
    if cost_diff:
        md += ["", "## Plans whose cost the validators compute differently", "",
               "| config | problem | ocplan validate | unified-planning |", "|---|---|---|---|"]
        md += [f"| {r['config']} | {r['domain']}/{r['problem']} | {r['cost_ocplan_validate']} "
               f"| {r['cost_up']} |" for r in cost_diff]
        head.append(f"**{len(cost_diff)} plans whose cost ocplan validate and unified-planning "
                    "compute differently** (see the table)")
    return "\n".join(md) + "\n", head


# --------------------------------------------------------------------------- main

def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dir", default=str(harness.ADL_DIR),
                    help="benchmark set: <domain>/domain.pddl + <domain>/pNN.pddl "
                         "(default: the repository's tests/data/adl)")
    ap.add_argument("--configs", default=",".join(CONFIGS),
                    help="comma-separated: " + ", ".join(harness.builtin_configs()) +
                         ", or ocplan:SEARCH:HEURISTIC (default: %(default)s)")
    ap.add_argument("--domains", help="comma-separated domain names (default: all)")
    ap.add_argument("--problems", help="comma-separated problem names, e.g. p01,p02")
    ap.add_argument("--first", type=int, help="only the first N problems of each domain")
    ap.add_argument("--limit", "--time-limit", dest="time_limit", type=float, default=20.0,
                    help="wall-time limit per run in seconds, whole process (default 20)")
    ap.add_argument("--grace", type=float, default=1.0,
                    help="extra seconds before the hard kill (a run finishing after --limit "
                         "counts as a timeout; default 1)")
    ap.add_argument("--repeat", type=int, default=1,
                    help="runs per configuration and problem; tables use the run of median "
                         "wall time (run k has PYTHONHASHSEED=k-1 unless --hashseed)")
    ap.add_argument("--hashseed", help="set PYTHONHASHSEED for every run")
    ap.add_argument("--out", default=str(harness.BENCH_DIR / "results" / "adl"),
                    help="output directory (default bench/results/adl)")
    ap.add_argument("--resume", action="store_true",
                    help="keep DIR/results.csv and skip runs already in it")
    ap.add_argument("--summary-only", action="store_true",
                    help="only rewrite OUT/summary.md from OUT/results.csv")
    ap.add_argument("--revalidate", action="store_true",
                    help="re-check the stored plans of OUT with both validators, then summarise")
    args = ap.parse_args(argv)
    if args.repeat < 1:
        ap.error("--repeat must be at least 1")
    harness.exit_on_sigterm()

    bench_dir = Path(args.dir)
    if not bench_dir.is_dir():
        print(f"error: benchmark directory {bench_dir} not found (give one with --dir)",
              file=sys.stderr)
        return 2
    all_problems = harness.ipc_problems(bench_dir)
    if not all_problems:
        print(f"error: no <domain>/domain.pddl + <domain>/pNN.pddl problems in {bench_dir}",
              file=sys.stderr)
        return 2
    out = Path(args.out)
    csv_path = out / "results.csv"
    header_path = out / "header.md"

    def finish(rows: list[dict], header: list[str]) -> int:
        text, head = summarize(rows, len(all_problems), header)
        harness.write_report([text.rstrip("\n")], out / "summary.md")
        print()
        print("\n".join(head))
        print(f"\nwrote {csv_path} and {out / 'summary.md'}")
        return 0

    if args.summary_only or args.revalidate:
        rows = revalidate(out, all_problems) if args.revalidate else harness.read_rows(csv_path)
        if args.summary_only and any(r.get("valid_up") == "pending" for r in rows):
            print("note: unified-planning has not checked every plan yet ('pending'); "
                  "--revalidate runs it", file=sys.stderr)
        if not rows:
            print(f"error: no results in {csv_path}", file=sys.stderr)
            return 2
        header = header_path.read_text().splitlines() if header_path.exists() else \
            ["# ADL benchmark summary"]
        return finish(rows, header)

    try:
        configs = [harness.resolve_config(s.strip()) for s in args.configs.split(",") if s.strip()]
        problems = harness.select_problems(all_problems, args.domains, args.problems, args.first)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    for cfg in configs:
        ok, where = cfg.available()
        if not ok:
            print(f"error: {cfg.name}: {where} not found (set OCPLAN_VENV)", file=sys.stderr)
            return 2
    if not harness.ocplan_validate_available():
        print(f"error: `{harness.OCPLAN} validate` is not available", file=sys.stderr)
        return 2

    out.mkdir(parents=True, exist_ok=True)
    started = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    cmd = " ".join(shlex.quote(a) for a in [Path(sys.argv[0]).as_posix()] +
                   (sys.argv[1:] if argv is None else list(argv)))
    header = ["# ADL benchmark summary", "",
              f"- started: {started}",
              f"- command: `python {cmd}`",
              f"- benchmark set: {bench_dir} ({len(problems)} of {len(all_problems)} problems)",
              f"- machine: {harness.machine_note()} (shared with other work: timings are noisy, "
              "read medians and ratios)",
              f"- wall-time limit per run: {args.time_limit:g} s, whole process (hard kill "
              f"after {args.time_limit + args.grace:g} s); sequential runs, configurations back "
              "to back per problem",
              "- configurations: " + ", ".join(f"`{c.name}` ({c.description})" for c in configs),
              "- plan validation: `ocplan validate` (exit code 0, after each run) and "
              "unified-planning's PlanValidator (bench/upcheck.py, after all runs; n/a on "
              "domains with derived predicates)",
              f"- runs per configuration and problem: {args.repeat}"
              + (" (tables: the run of median wall time)" if args.repeat > 1 else ""),
              f"- planners from: {harness.VENV}",
              f"- ocplan code: {harness.code_version()} at start"]
    header_path.write_text("\n".join(header) + "\n")
    harness.run_all(configs, problems, out, FIELDS, check_plan, args.time_limit, args.grace,
                    args.repeat, args.hashseed, args.resume)
    rows = harness.read_rows(csv_path)
    up_pass(out, rows, all_problems)   # after the runs: seconds per task, not timed
    return finish(rows, header)


if __name__ == "__main__":
    sys.exit(main())
