"""Run ocplan on the PDDL domains shipped with pddlgym and tabulate what it does with them.

pddlgym (https://github.com/tomsilver/pddlgym, on PyPI) ships its domains as
``pddlgym/pddl/<name>.pddl`` with problems ``pddlgym/pddl/<name>/problem*.pddl`` (and test
problems in ``<name>_test/``).  Many use ADL: forall, exists, :derived, when, or, ...

For every domain file this script lists the constructs it (and the problems tried) use, runs
``ocplan solve`` on the first few problems (default 3, taken from ``<name>/``, else from
``<name>_test/``) with a wall-time limit, checks every plan with ``ocplan validate``, and
prints a Markdown table, then every refusal (exit 2 or 3) and every crash (exit 70, any other
unexpected exit, or a traceback) with the command that reproduces it.  Nothing is copied from
pddlgym; the runs work in a temporary directory.

Standard library only; ocplan is run as a subprocess (``--ocplan``, default: ``ocplan`` beside
this interpreter, else on PATH, else ``python -m ocplan``).

    python bench/pddlgym_domains.py [PDDL_DIR] [--first 3] [--limit 20] [--jobs 1]
                                    [--domains a,b] [--out FILE]

Without PDDL_DIR the folder is found with ``importlib.util.find_spec("pddlgym")`` (which does
not import pddlgym, so gym need not work), in this interpreter or in ``--pddlgym-python``'s.
"""
import argparse
import concurrent.futures
import importlib.util
import os
import re
import shlex
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

EXIT_MEANING = {0: "solved", 1: "invalid", 2: "refused (input)", 3: "refused (unsupported)",
                10: "unsolvable", 11: "unsolved", 20: "timeout", 21: "memout", 70: "crash"}

# --- locating things ----------------------------------------------------------------------------


def find_pddl_dir(python: str | None) -> Path:
    if python is None:
        spec = importlib.util.find_spec("pddlgym")
        if spec is None or not spec.submodule_search_locations:
            sys.exit("pddlgym is not importable here: give its pddl folder, or --pddlgym-python")
        return Path(list(spec.submodule_search_locations)[0]) / "pddl"
    code = ("import importlib.util; s = importlib.util.find_spec('pddlgym'); "
            "print(list(s.submodule_search_locations)[0] if s else '')")
    out = subprocess.run([python, "-c", code], capture_output=True, text=True).stdout.strip()
    if not out:
        sys.exit(f"pddlgym is not importable by {python}")
    return Path(out) / "pddl"


def ocplan_command(given: str | None) -> list[str]:
    if given:
        return shlex.split(given)
    beside = Path(sys.executable).parent / "ocplan"
    if beside.is_file():
        return [str(beside)]
    on_path = shutil.which("ocplan")
    return [on_path] if on_path else [sys.executable, "-m", "ocplan"]


def natural_key(path: Path):
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", path.name)]


def problems_of(pddl_dir: Path, name: str) -> tuple[list[Path], str]:
    for folder in (name, f"{name}_test"):
        found = sorted((pddl_dir / folder).glob("*.pddl"), key=natural_key)
        if found:
            return found, folder
    return [], ""

# --- which constructs a file uses ----------------------------------------------------------------


def sexpr(text: str):
    """The top-level lists of ``text`` (comments dropped, atoms lower-cased)."""
    text = re.sub(r";[^\n]*", " ", text).lower()
    stack = [[]]
    for token in re.findall(r"\(|\)|[^\s()]+", text):
        if token == "(":
            stack.append([])
        elif token == ")":
            if len(stack) == 1:
                raise ValueError("unbalanced parentheses")
            done = stack.pop()
            stack[-1].append(done)
        else:
            stack[-1].append(token)
    if len(stack) != 1:
        raise ValueError("unbalanced parentheses")
    return stack[0]


NUMERIC = {"increase", "decrease", "assign", "scale-up", "scale-down", "<", ">", "<=", ">="}


def constructs(files: list[Path]) -> set[str]:
    """forall, exists, :derived, when, or, imply, not (in a condition), =, numeric, either,
    probabilistic (PPDDL)."""
    found: set[str] = set()

    def walk(node, condition: bool):
        if not isinstance(node, list):
            return
        head = node[0] if node and isinstance(node[0], str) else None
        if head in ("forall", "exists", "when", "or", "imply"):
            found.add(head)
        if head == "not" and condition:
            found.add("not")
        if head == "=" and condition:
            found.add("=")
        if head in NUMERIC or head in (":functions", "total-cost"):
            found.add("numeric")
        if head == "either":
            found.add("either")
        if head == ":derived":
            found.add(":derived")
        if head == "probabilistic":
            found.add("probabilistic")
        if head == "when":  # (when CONDITION EFFECT)
            for i, child in enumerate(node[1:]):
                walk(child, condition=(i == 0))
            return
        for i, child in enumerate(node):
            if isinstance(child, str):
                continue
            if head in (":precondition", ":goal", ":derived", ":constraints"):
                walk(child, True)
            elif head == ":effect":
                walk(child, False)
            elif isinstance(node[i - 1], str) and node[i - 1] in (":precondition", ":effect"):
                walk(child, node[i - 1] == ":precondition")
            else:
                walk(child, condition)

    for f in files:
        try:
            for top in sexpr(f.read_text(errors="replace")):
                walk(top, False)
        except ValueError as e:
            found.add(f"unreadable ({e})")
    return found


ORDER = ["forall", "exists", ":derived", "when", "or", "imply", "not", "=", "either", "numeric",
         "probabilistic"]
# A run longer than the limit by more than this did not honour --time-limit.
OVERRUN_S = 2.0

# --- running ocplan -------------------------------------------------------------------------------


def run(cmd: list[str], limit: float) -> tuple[int | None, str, str, float]:
    start = time.monotonic()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        out, err = proc.communicate(timeout=limit)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, err = proc.communicate()
        return None, out, err, time.monotonic() - start
    return proc.returncode, out, err, time.monotonic() - start


def first_line(text: str) -> str:
    lines = [ln for ln in text.splitlines() if ln.strip()]
    if any(ln.startswith("Traceback") for ln in lines):
        return lines[-1].strip()  # the exception line
    return lines[0].strip() if lines else ""


def attempt(ocplan: list[str], domain: Path, problem: Path, limit: float, work: Path) -> dict:
    plan = work / f"{domain.stem}--{problem.parent.name}--{problem.stem}.plan"
    solve = [*ocplan, "solve", str(problem), "--domain", str(domain), "--plan-file", str(plan),
             "--quiet", "--time-limit", str(limit)]
    code, out, err, wall = run(solve, limit + 10)
    r = {"problem": problem, "code": code, "wall": wall, "valid": None, "message": "",
         "command": shlex.join([*ocplan, "solve", str(problem), "--domain", str(domain),
                                "--time-limit", f"{limit:g}"])}
    traceback = "Traceback" in err
    if code is None:
        r["outcome"], r["message"] = "timeout", f"killed after {limit + 10:g} s wall"
    elif traceback or code not in EXIT_MEANING or code == 70 or code == 1:
        r["outcome"], r["message"] = "crash", f"exit {code}: {first_line(err)}"
    else:
        r["outcome"] = EXIT_MEANING[code]
        if code in (2, 3):
            r["message"] = f"exit {code}: {first_line(err)}"
    if r["wall"] > limit + OVERRUN_S:
        r["overrun"] = (f"ran {r['wall']:.1f} s with --time-limit {limit:g}, " +
                        ("then killed" if code is None else f"exit {code}"))
    if code == 0:
        check = [*ocplan, "validate", str(plan), "--domain", str(domain), "--problem", str(problem)]
        vcode, vout, verr, _ = run(check, 120)
        r["valid"] = vcode == 0
        if vcode != 0:
            r["message"] = f"validate exit {vcode}: {first_line(verr) or first_line(vout)}"
            r["command"] += " --plan-file plan.txt"
            r["validate_command"] = shlex.join([*ocplan, "validate", "plan.txt", "--domain",
                                                str(domain), "--problem", str(problem)])
            if vcode is None or vcode == 70 or "Traceback" in verr:
                r["outcome"] = "crash"
    return r

# --- the report ----------------------------------------------------------------------------------


def md_cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("pddl_dir", nargs="?", type=Path, help="pddlgym's pddl folder")
    ap.add_argument("--pddlgym-python", help="an interpreter that can import pddlgym")
    ap.add_argument("--ocplan", help="the ocplan command (default: see the module docstring)")
    ap.add_argument("--first", type=int, default=3, help="problems per domain (default 3)")
    ap.add_argument("--limit", type=float, default=20.0, help="seconds per solve (default 20)")
    ap.add_argument("--jobs", type=int, default=1, help="runs at once (default 1)")
    ap.add_argument("--domains", help="comma-separated domain names (default: all)")
    ap.add_argument("--out", type=Path, help="also write the report to this file")
    args = ap.parse_args(argv)

    pddl_dir = args.pddl_dir or find_pddl_dir(args.pddlgym_python)
    if not pddl_dir.is_dir():
        sys.exit(f"not a folder: {pddl_dir}")
    ocplan = ocplan_command(args.ocplan)
    domains = sorted(pddl_dir.glob("*.pddl"), key=natural_key)
    if args.domains:
        wanted = set(args.domains.split(","))
        domains = [d for d in domains if d.stem in wanted]

    jobs, rows = [], {}
    for domain in domains:
        problems, folder = problems_of(pddl_dir, domain.stem)
        tried = problems[:args.first]
        rows[domain] = {"folder": folder, "available": len(problems), "tried": tried,
                        "constructs": constructs([domain, *tried]), "results": []}
        jobs += [(domain, p) for p in tried]

    with tempfile.TemporaryDirectory(prefix="pddlgym-ocplan-") as tmp:
        with concurrent.futures.ThreadPoolExecutor(max(1, args.jobs)) as pool:
            futures = {pool.submit(attempt, ocplan, d, p, args.limit, Path(tmp)): d
                       for d, p in jobs}
            for n, fut in enumerate(concurrent.futures.as_completed(futures), 1):
                r = fut.result()
                rows[futures[fut]]["results"].append(r)
                print(f"[{n}/{len(jobs)}] {futures[fut].stem}/{r['problem'].name}: {r['outcome']}"
                      f" {r['wall']:.2f}s {r['message']}", file=sys.stderr)

    lines = [f"pddlgym folder: `{pddl_dir}`; ocplan: `{shlex.join(ocplan)}`; first {args.first} "
             f"problems of each domain, {args.limit:g} s each.", "",
             "| domain | constructs | problems tried | solved | valid | refused | other | "
             "median time (s) |", "|---|---|---|---|---|---|---|---|"]
    totals = dict.fromkeys(["tried", "solved", "valid", "refused"], 0)
    failures = []
    for domain, row in rows.items():
        res = sorted(row["results"], key=lambda r: natural_key(r["problem"]))
        used = [c for c in ORDER if c in row["constructs"]] + \
            sorted(c for c in row["constructs"] if c not in ORDER)
        solved = [r for r in res if r["outcome"] == "solved"]
        valid = [r for r in solved if r["valid"]]
        refused = [r for r in res if r["outcome"].startswith("refused")]
        others: dict[str, int] = {}
        for r in res:
            if r["outcome"] not in ("solved",) and not r["outcome"].startswith("refused"):
                others[r["outcome"]] = others.get(r["outcome"], 0) + 1
        messages = sorted({r["message"] for r in refused})
        tried = f"{len(res)}" + (f" (of {row['available']} in `{row['folder']}/`)"
                                 if row["available"] else " (no problem folder)")
        median = f"{statistics.median(r['wall'] for r in solved):.2f}" if solved else "-"
        lines.append("| " + " | ".join(md_cell(c) for c in [
            domain.stem, ", ".join(used) or "STRIPS", tried, str(len(solved)),
            f"{len(valid)}/{len(solved)}", f"{len(refused)}: " + "; ".join(messages)
            if refused else "0", ", ".join(f"{k} {v}" for k, v in sorted(others.items())) or "-",
            median]) + " |")
        totals["tried"] += len(res)
        totals["solved"] += len(solved)
        totals["valid"] += len(valid)
        totals["refused"] += len(refused)
        failures += [r for r in res if r["outcome"].startswith("refused") or "overrun" in r or
                     r["outcome"] == "crash" or (r["outcome"] == "solved" and not r["valid"])]
    lines += ["", f"Total: {len(rows)} domains, {totals['tried']} problems tried, "
              f"{totals['solved']} solved, {totals['valid']} valid, {totals['refused']} refused.",
              "", "## Refusals, crashes, invalid plans and time-limit overruns", "",
              "One line per domain and message (the command reproduces its first problem).", ""]
    if not failures:
        lines.append("None.")
    seen: dict[tuple, list] = {}
    for r in failures:
        kind = "time-limit overrun" if "overrun" in r and r["outcome"] in ("solved", "timeout") \
            else r["outcome"]
        what = r.get("overrun") if kind == "time-limit overrun" else r["message"]
        seen.setdefault((r["command"].split(" --domain ")[1], kind,
                         re.sub(r"ran [0-9.]+ s", "ran N s", what)), []).append((r, what))
    for (_, kind, _), group in seen.items():
        r, what = group[0]
        more = f" ({len(group)} problems)" if len(group) > 1 else ""
        lines.append(f"- {kind}{more}: {what}\n  `{r['command']}`")
        if "validate_command" in r:
            lines.append(f"  then `{r['validate_command']}`")
    report = "\n".join(lines) + "\n"
    print(report)
    if args.out:
        args.out.write_text(report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
