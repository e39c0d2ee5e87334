"""Shared pieces of the benchmark scripts: where things are, how to run one
planner process with a wall-time limit and measure it, and the planner
configurations (ocplan, pyperplan, Fast Downward).

Standard library only: the harness must not depend on the code it measures.
"""
from __future__ import annotations

import csv
import json
import os
import re
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

BENCH_DIR = Path(__file__).resolve().parent
REPO_DIR = BENCH_DIR.parent
# the repository's copy of the IPC set (byte-for-byte the shared benchmarks/ipc);
# OCPLAN_IPC_DIR overrides it
IPC_DIR = Path(os.environ.get("OCPLAN_IPC_DIR", str(REPO_DIR / "tests" / "data" / "ipc")))
ADL_DIR = REPO_DIR / "tests" / "data" / "adl"      # the 53 ADL problems (shared benchmarks/adl)
VENV = Path(os.environ.get("OCPLAN_VENV", "/work/venv"))
PYTHON = VENV / "bin" / "python"
OCPLAN = VENV / "bin" / "ocplan"
PYPERPLAN = VENV / "bin" / "pyperplan"
FAST_DOWNWARD = VENV / "lib" / "python3.11" / "site-packages" / "up_fast_downward" / \
    "downward" / "fast-downward.py"


# --------------------------------------------------------------------------- problems

@dataclass(frozen=True)
class Problem:
    domain_name: str
    name: str            # "p01"
    domain_file: Path
    problem_file: Path

    @property
    def key(self) -> str:
        return f"{self.domain_name}/{self.name}"


def ipc_problems(root: Path = IPC_DIR) -> list[Problem]:
    """Every ``<domain>/pNN.pddl`` under root, sorted by domain then problem."""
    out = []
    for ddir in sorted(p for p in root.iterdir() if p.is_dir()):
        dom = ddir / "domain.pddl"
        if not dom.exists():
            continue
        for prob in sorted(ddir.glob("p[0-9]*.pddl")):
            out.append(Problem(ddir.name, prob.stem, dom, prob))
    return out


# --------------------------------------------------------------------------- one measured run

@dataclass
class Measured:
    returncode: int | None      # None when killed at the wall-time limit
    wall_s: float
    peak_rss_mb: float
    killed: bool
    stdout: str
    stderr: str
    cpu_s: float = 0.0          # user + system CPU of the process and its waited-for children


def _kill_group(pgid: int) -> None:
    try:
        os.killpg(pgid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def exit_on_sigterm() -> None:
    """Turn SIGTERM into SystemExit, so that run_measured kills the running planner."""
    def handler(signum, frame):
        raise SystemExit(128 + signum)
    signal.signal(signal.SIGTERM, handler)


def run_measured(argv: list[str], cwd: Path, hard_limit_s: float,
                 env: dict[str, str] | None = None) -> Measured:
    """Run argv as its own process group; kill the whole group after
    hard_limit_s.  Wall time covers the whole process (interpreter start
    included); peak RSS is the largest of the process and its waited-for
    children (``os.wait4``'s rusage, in KiB on Linux).  On Linux that figure
    is never below this process's own resident memory (``ru_maxrss`` is kept
    across exec), so ``run_one`` takes ocplan's own reading
    (``statistics.peak_memory_mb``) where its output has one."""
    out_path, err_path = cwd / ".bench-stdout", cwd / ".bench-stderr"
    with open(out_path, "wb") as fout, open(err_path, "wb") as ferr:
        start = time.perf_counter()
        proc = subprocess.Popen(argv, cwd=cwd, stdin=subprocess.DEVNULL, stdout=fout,
                                stderr=ferr, env=env, start_new_session=True)
        killed = threading.Event()

        def on_timeout() -> None:
            killed.set()
            _kill_group(proc.pid)

        timer = threading.Timer(hard_limit_s, on_timeout)
        timer.start()
        try:
            _, status, usage = os.wait4(proc.pid, 0)
        except BaseException:  # interrupted (Ctrl-C, SIGTERM): take the planner down too
            timer.cancel()
            _kill_group(proc.pid)
            raise
        wall = time.perf_counter() - start
        timer.cancel()
        proc.returncode = os.waitstatus_to_exitcode(status)  # already reaped
        _kill_group(proc.pid)  # stragglers (e.g. Fast Downward's search component)
    stdout = out_path.read_text(errors="replace")
    stderr = err_path.read_text(errors="replace")
    out_path.unlink()
    err_path.unlink()
    return Measured(None if killed.is_set() else proc.returncode, wall,
                    usage.ru_maxrss / 1024.0, killed.is_set(), stdout, stderr,
                    usage.ru_utime + usage.ru_stime)


def timed(cmd: list[str], cwd: str | Path, timeout_s: float = 300
          ) -> tuple[float, float, subprocess.CompletedProcess]:
    """Run ``cmd`` (killed after ``timeout_s``): wall seconds, the child's user CPU
    seconds and the process (returncode None and no output after a kill).  For
    the small paper-16 scripts; ``run_measured`` is the benchmark's full runner."""
    import resource

    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout_s)
    except subprocess.TimeoutExpired:
        proc = subprocess.CompletedProcess(cmd, None, "", f"killed after {timeout_s} s")
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, after.ru_utime - before.ru_utime, proc


def fast_downward_script() -> Path:
    """fast-downward.py inside the installed up_fast_downward package."""
    import importlib.util

    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        sys.exit("up_fast_downward is not installed in this Python")
    return Path(list(spec.submodule_search_locations)[0]) / "downward" / "fast-downward.py"


# --------------------------------------------------------------------------- configurations

@dataclass
class RunFiles:
    """The files of one run, all inside a private temporary directory."""
    workdir: Path
    domain: Path
    problem: Path
    plan: Path
    time_limit: float


@dataclass
class Outcome:
    status: str                      # solved, unsolvable, unsolved, timeout, memout, error, unsupported
    plan_file: Path | None = None
    expansions: int | None = None
    cost: int | None = None
    extra: dict = field(default_factory=dict)
    note: str = ""


@dataclass
class Config:
    name: str                 # column "config", e.g. "ocplan-default"
    planner: str              # column "planner": ocplan, pyperplan, fd
    description: str
    argv: Callable[[RunFiles], list[str]]
    interpret: Callable[[Measured, RunFiles], Outcome]

    def available(self) -> tuple[bool, str]:
        if self.planner == "ocplan":
            return OCPLAN.exists(), str(OCPLAN)
        if self.planner == "pyperplan":
            return PYPERPLAN.exists(), str(PYPERPLAN)
        if self.planner == "fd":
            return FAST_DOWNWARD.exists(), str(FAST_DOWNWARD)
        return False, "unknown planner"


def _first_line(text: str, limit: int = 160) -> str:
    for line in text.strip().splitlines()[::-1]:
        if line.strip():
            return line.strip()[:limit]
    return ""


# ---- ocplan

_OCPLAN_STATUS = {0: "solved", 10: "unsolvable", 11: "unsolved", 20: "timeout", 21: "memout",
                  2: "error", 3: "unsupported", 70: "error"}


_BYTE_COMPILED = False


def byte_compile_ocplan() -> None:
    """Write the byte code of the ocplan package the runs will import (the
    venv's Python with this process's PYTHONPATH), once per process.  pip
    install does this for users; a snapshot on PYTHONPATH, or a machine with
    PYTHONDONTWRITEBYTECODE set, would otherwise compile every module again
    in every run (0.08 s of a 0.15 s start-up here), which is no cost of
    ocplan's."""
    global _BYTE_COMPILED
    if _BYTE_COMPILED:
        return
    _BYTE_COMPILED = True
    try:
        where = subprocess.run([str(PYTHON), "-c", "import ocplan, os; "
                                "print(os.path.dirname(ocplan.__file__))"],
                               capture_output=True, text=True, timeout=60).stdout.strip()
        if where:
            subprocess.run([str(PYTHON), "-m", "compileall", "-q", where],
                           capture_output=True, timeout=300)
    except (OSError, subprocess.TimeoutExpired):
        pass  # the runs still work, only their start-up is slower


def ocplan_config(name: str, search: str | None, heuristic: str | None,
                  description: str, extra_args: tuple[str, ...] = ()) -> Config:
    byte_compile_ocplan()
    def argv(f: RunFiles) -> list[str]:
        cmd = [str(OCPLAN), "solve", str(f.problem), "--domain", str(f.domain),
               "--plan-file", str(f.plan), "--quiet", "--json",
               "--time-limit", f"{f.time_limit:g}"]
        if search:
            cmd += ["--search", search]
        if heuristic:
            cmd += ["--heuristic", heuristic]
        return cmd + list(extra_args)

    def interpret(m: Measured, f: RunFiles) -> Outcome:
        if m.killed:
            return Outcome("timeout", note="killed at the hard limit")
        status = _OCPLAN_STATUS.get(m.returncode, "error")
        out = Outcome(status)
        try:
            data = json.loads(m.stdout.strip().splitlines()[-1])
        except (json.JSONDecodeError, IndexError):
            data = None
        if data is not None:
            st = data.get("statistics") or {}
            out.expansions = st.get("expanded")
            out.cost = data.get("cost")
            out.extra = {k: st.get(k) for k in ("instantiate_s", "search_s", "facts",
                                                "operators", "generated", "evaluated",
                                                "peak_memory_mb")}
        if status == "solved":
            out.plan_file = f.plan if f.plan.exists() else None
            if out.plan_file is None:
                out.note = "exit 0 but no plan file"
        elif status in ("error", "unsupported"):
            out.note = _first_line(m.stderr)
        return out

    return Config(name, "ocplan", description, argv, interpret)


# ---- pyperplan

def pyperplan_config(name: str, search: str, heuristic: str, description: str) -> Config:
    def argv(f: RunFiles) -> list[str]:
        return [str(PYPERPLAN), "-s", search, "-H", heuristic, str(f.domain), str(f.problem)]

    def interpret(m: Measured, f: RunFiles) -> Outcome:
        if m.killed:
            return Outcome("timeout", note="killed at the hard limit")
        log = m.stdout + m.stderr
        exp = re.findall(r"(\d+) Nodes expanded", log)
        soln = f.problem.with_name(f.problem.name + ".soln")
        if m.returncode == 0 and soln.exists():
            return Outcome("solved", plan_file=soln, expansions=int(exp[-1]) if exp else None)
        if "SemanticError" in log or "ParseError" in log:
            return Outcome("unsupported", note=_first_line(m.stderr))
        if m.returncode == 0 and ("No solution could be found" in log
                                  or "No operators left" in log or "no solution" in log.lower()):
            return Outcome("unsolved", expansions=int(exp[-1]) if exp else None)
        if "MemoryError" in log:
            return Outcome("memout")
        return Outcome("error", note=_first_line(m.stderr))

    return Config(name, "pyperplan", description, argv, interpret)


# ---- Fast Downward

def fd_available() -> bool:
    try:
        import importlib.util
        if importlib.util.find_spec("up_fast_downward") is not None:
            return True
    except (ImportError, ValueError):
        pass
    return FAST_DOWNWARD.exists()


def fd_log_figures(log: str) -> dict:
    """Plan length, plan cost and expansions (the last "Expanded" line) from a
    Fast Downward log; None where the log does not say."""
    length = re.search(r"Plan length: (\d+) step", log)
    cost = re.search(r"Plan cost: (\d+)", log)
    expanded = re.findall(r"Expanded (\d+) state", log)
    return {"length": int(length.group(1)) if length else None,
            "cost": int(cost.group(1)) if cost else None,
            "expanded": int(expanded[-1]) if expanded else None}


def fd_config(name: str, component_args: list[str], description: str) -> Config:
    def argv(f: RunFiles) -> list[str]:
        return [str(PYTHON), str(FAST_DOWNWARD), "--overall-time-limit", f"{int(f.time_limit)}s",
                "--plan-file", str(f.plan), str(f.domain), str(f.problem), *component_args]

    def interpret(m: Measured, f: RunFiles) -> Outcome:
        if m.killed:
            return Outcome("timeout", note="killed at the hard limit")
        log = m.stdout + m.stderr
        expansions = fd_log_figures(log)["expanded"]
        # driver exit codes (driver/returncodes.py): 0 plan found, 10/11 unsolvable,
        # 12 unsolved (incomplete), 20-24 out of memory/time, 30-37 errors
        code = m.returncode
        if code == 0 and f.plan.exists():
            return Outcome("solved", plan_file=f.plan, expansions=expansions)
        status = {10: "unsolvable", 11: "unsolvable", 12: "unsolved", 20: "memout",
                  21: "timeout", 22: "memout", 23: "timeout", 24: "timeout",
                  34: "unsupported", 37: "unsupported"}.get(code, "error")
        return Outcome(status, expansions=expansions,
                       note="" if status != "error" else f"exit {code}: {_first_line(log)}")

    return Config(name, "fd", description, argv, interpret)


def builtin_configs() -> dict[str, Config]:
    cfgs = [
        ocplan_config("ocplan-default", None, None,
                      "ocplan default (lazy GBFS + hFF, preferred operators)"),
        ocplan_config("ocplan-gbfs-hff", "gbfs", "hff", "ocplan eager GBFS + hFF"),
        ocplan_config("ocplan-astar-lmcut", "astar", "lmcut", "ocplan A* + LM-cut"),
        pyperplan_config("pyperplan-gbfs-hff", "gbf", "hff", "pyperplan GBFS + hFF"),
        pyperplan_config("pyperplan-astar-hmax", "astar", "hmax", "pyperplan A* + hmax"),
        fd_config("fd-lazy-hff", ["--evaluator", "h=ff()", "--search",
                                  "lazy_greedy([h],preferred=[h])"],
                  "Fast Downward lazy GBFS + hFF, preferred operators"),
        fd_config("fd-astar-lmcut", ["--search", "astar(lmcut())"],
                  "Fast Downward A* + LM-cut"),
        ocplan_config("ocplan-optimal", None, None,
                      "ocplan --optimal (A* + LM-cut, symmetry; A* + hmax on ADL tasks)",
                      ("--optimal",)),
        fd_config("fd-astar-blind", ["--search", "astar(blind())"], "Fast Downward A* + blind"),
        fd_config("fd-astar-hmax", ["--search", "astar(hmax())"], "Fast Downward A* + hmax"),
    ]
    return {c.name: c for c in cfgs}


DEFAULT_CONFIGS = ["ocplan-default", "ocplan-gbfs-hff", "ocplan-astar-lmcut",
                   "pyperplan-gbfs-hff", "fd-lazy-hff", "fd-astar-lmcut"]


def resolve_config(spec: str) -> Config:
    """A built-in name, or ``ocplan:SEARCH:HEURISTIC`` for any ocplan pair."""
    known = builtin_configs()
    if spec in known:
        return known[spec]
    if spec.startswith("ocplan:"):
        parts = spec.split(":")
        if len(parts) != 3 or not parts[1] or not parts[2]:
            raise ValueError(f"bad config {spec!r}: expected ocplan:SEARCH:HEURISTIC")
        return ocplan_config(f"ocplan-{parts[1]}-{parts[2]}", parts[1], parts[2],
                             f"ocplan {parts[1]} + {parts[2]}")
    raise ValueError(f"unknown config {spec!r}; known: {', '.join(known)} "
                     f"or ocplan:SEARCH:HEURISTIC")


# --------------------------------------------------------------------------- plan validation

def ocplan_validate_available() -> bool:
    """True when ``ocplan validate`` exists (another engineer's command)."""
    if not OCPLAN.exists():
        return False
    try:
        r = subprocess.run([str(OCPLAN), "validate", "--help"], capture_output=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired):
        return False
    return r.returncode == 0


def validate_with_ocplan(plan: Path, domain: Path, problem: Path) -> tuple[bool | None, str]:
    """``ocplan validate --json``: (True/False, reason), or (None, why) if it could not judge."""
    ok, reason, _ = ocplan_validate_json(plan, domain, problem)
    return ok, reason


def ocplan_validate_json(plan: Path, domain: Path, problem: Path
                         ) -> tuple[bool | None, str, dict]:
    """``ocplan validate --json``: (exit code 0?, reason, the "symbolic" object),
    or (None, why, {}) if it could not judge (exit code other than 0 or 1)."""
    try:
        r = subprocess.run([str(OCPLAN), "validate", str(plan), "--domain", str(domain),
                            "--problem", str(problem), "--json"],
                           capture_output=True, text=True, timeout=120)
    except subprocess.TimeoutExpired:
        return None, "ocplan validate timed out", {}
    if r.returncode not in (0, 1):
        return None, f"ocplan validate exit {r.returncode}: {_first_line(r.stderr)}", {}
    reason = ""
    sym: dict = {}
    try:
        data = json.loads(r.stdout)
        sym = data.get("symbolic") or {}
        reason = str(sym.get("reason") or "")
        if r.returncode != 0 and sym.get("message"):
            reason = f"{reason}: {sym['message']}" if reason else str(sym["message"])
    except json.JSONDecodeError:
        pass
    return r.returncode == 0, reason, sym


def validate_with_plancheck(plan: Path, domain: Path, problem: Path) -> tuple[bool | None, str]:
    """bench/plancheck.py, in-process (it shares no code with any planner)."""
    sys.path.insert(0, str(BENCH_DIR))
    try:
        import plancheck
    finally:
        sys.path.pop(0)
    try:
        v = plancheck.check_files(domain, problem, plan)
    except plancheck.CheckError as e:
        return None, f"plancheck: {e}"
    return v.valid, v.reason


# --------------------------------------------------------------------------- benchmark runs, rows
# (shared by run_ipc.py and run_adl.py; each adds its own validator columns)

BASE_FIELDS = ["planner", "config", "domain", "problem", "status", "wall_s", "plan_length",
               "cost", "expansions", "valid", "cpu_s", "peak_rss_mb", "exit_code",
               "instantiate_s", "search_s", "operators"]
RUN_FIELDS = ["note", "run", "hashseed"]

PlanCheck = Callable[[dict, Path, Problem], None]
"""``check(row, plan, problem)``: fills plan_length, cost (if missing), valid and
the script's validator columns of a solved run's row (plan is still in the
run's temporary directory)."""


def select_problems(problems: list[Problem], domains: str | None = None,
                    names: str | None = None, first: int | None = None) -> list[Problem]:
    """The ``--domains a,b``, ``--problems p01,p02`` and ``--first N`` filters;
    ValueError for an unknown domain or an empty selection."""
    if domains:
        want = {d.strip() for d in domains.split(",")}
        unknown = want - {p.domain_name for p in problems}
        if unknown:
            raise ValueError(f"unknown domain(s): {', '.join(sorted(unknown))}")
        problems = [p for p in problems if p.domain_name in want]
    if names:
        want = {p.strip() for p in names.split(",")}
        problems = [p for p in problems if p.name in want]
    if first:
        problems = [p for p in problems if int(p.name[1:]) <= first]
    if not problems:
        raise ValueError("no problem matches the filters")
    return problems


def plan_suffix(run: int) -> str:
    return "" if run == 1 else f"-r{run}"


def add_note(row: dict, text: str) -> None:
    row["note"] = (row.get("note", "") + f"; {text}").lstrip("; ")


def combine_verdicts(verdicts: list[bool | None]) -> str:
    """The ``valid`` column from the checkers' verdicts (None: could not judge)."""
    judged = [v for v in verdicts if v is not None]
    if not judged:
        return "unchecked"
    if all(judged):
        return "yes"
    return "no" if not any(judged) else "disagree"


def run_one(cfg: Config, prob: Problem, time_limit: float, grace: float,
            env: dict[str, str], plans_dir: Path, check: PlanCheck | None,
            run: int = 1) -> dict:
    """One measured run in a private temporary directory: the CSV row (base
    columns, note, run, hashseed); a plan found is copied to
    ``plans_dir/CONFIG/DOMAIN-PROBLEM[-rK].plan`` and passed to ``check``."""
    with tempfile.TemporaryDirectory(prefix="ocplan-bench-") as tmp:
        work = Path(tmp)
        dom, pfile = fresh_copy(prob, work)
        files = RunFiles(work, dom, pfile, work / "plan.txt", time_limit)
        m = run_measured(cfg.argv(files), work, time_limit + grace, env)
        out = cfg.interpret(m, files)
        if out.status == "solved" and m.wall_s > time_limit:
            out = Outcome("timeout", note=f"finished after the limit ({m.wall_s:.2f} s)")
        row = {"planner": cfg.planner, "config": cfg.name, "domain": prob.domain_name,
               "problem": prob.name, "status": out.status, "wall_s": f"{m.wall_s:.3f}",
               "plan_length": "", "cost": "" if out.cost is None else out.cost,
               "expansions": "" if out.expansions is None else out.expansions,
               "valid": "", "cpu_s": f"{m.cpu_s:.3f}",
               "peak_rss_mb": f"{out.extra.get('peak_memory_mb') or m.peak_rss_mb:.1f}",
               "exit_code": "" if m.returncode is None else m.returncode,
               "instantiate_s": out.extra.get("instantiate_s") or "",
               "search_s": out.extra.get("search_s") or "",
               "operators": out.extra.get("operators") or "",
               "note": out.note, "run": run, "hashseed": env.get("PYTHONHASHSEED", "")}
        if out.status == "solved" and out.plan_file is not None:
            plan_copy = plans_dir / cfg.name / \
                f"{prob.domain_name}-{prob.name}{plan_suffix(run)}.plan"
            plan_copy.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(out.plan_file, plan_copy)
            if check is not None:
                check(row, out.plan_file, prob)
        elif out.status == "solved":
            row["valid"] = "no-plan-file"
    return row


def run_all(configs: list[Config], problems: list[Problem], out: Path, fields: list[str],
            check: PlanCheck | None, time_limit: float, grace: float = 1.0,
            repeat: int = 1, hashseed: str | None = None, resume: bool = False) -> Path:
    """Every configuration on every problem, sequentially, the configurations
    back to back per problem (so load on the machine hits them alike), ``repeat``
    runs each (run k with ``PYTHONHASHSEED=k-1`` unless ``hashseed`` fixes it);
    rows are appended to ``out/results.csv`` as they finish (``resume`` keeps
    the file and skips the runs in it).  Returns the CSV's path."""
    csv_path = out / "results.csv"
    out.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ)
    if hashseed is not None:
        env["PYTHONHASHSEED"] = hashseed
    done: set[tuple[str, str, str, int]] = set()
    if resume:
        done = {(r["config"], r["domain"], r["problem"], int(r.get("run") or 1))
                for r in read_rows(csv_path)}
    elif csv_path.exists():
        csv_path.unlink()
    new_file = not csv_path.exists()
    with open(csv_path, "a", newline="") as fcsv:
        writer = csv.DictWriter(fcsv, fieldnames=fields, restval="", extrasaction="ignore")
        if new_file:
            writer.writeheader()
        total = len(problems) * len(configs) * repeat
        i = 0
        for prob in problems:
            for cfg in configs:
                for run in range(1, repeat + 1):
                    i += 1
                    if (cfg.name, prob.domain_name, prob.name, run) in done:
                        continue
                    run_env = env
                    if repeat > 1 and hashseed is None:
                        run_env = dict(env, PYTHONHASHSEED=str(run - 1))
                    row = run_one(cfg, prob, time_limit, grace, run_env, out / "plans", check,
                                  run)
                    writer.writerow(row)
                    fcsv.flush()
                    print_row(i, total, cfg.name, prob.key, row)
    return csv_path


def print_row(i: int, total: int, config: str, key: str, row: dict) -> None:
    run = f" run {row['run']}" if int(row["run"]) > 1 else ""
    print(f"[{i}/{total}] {config:22s} {key:32s} {row['status']:11s} "
          f"{float(row['wall_s']):7.2f} s  len {row['plan_length'] or '-':>4} "
          f"exp {row['expansions'] or '-':>8}  valid {row['valid'] or '-'}{run}"
          + (f"  [{row['note'][:60]}]" if row['note'] else ""), flush=True)


def read_rows(csv_path: Path) -> list[dict]:
    if not csv_path.exists():
        return []
    with open(csv_path, newline="") as f:
        return list(csv.DictReader(f))


def write_rows(csv_path: Path, rows: list[dict], fields: list[str]) -> None:
    """Rewrite a results CSV atomically (``--revalidate``)."""
    tmp = csv_path.with_suffix(".csv.tmp")
    with open(tmp, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=fields, restval="", extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    tmp.replace(csv_path)


def median_runs(rows: list[dict]) -> list[dict]:
    """One row per (config, problem): with ``--repeat``, the run of median wall
    time (the lower median for an even count), so its status, plan length and
    expansions belong together; its ``valid`` is the worst verdict of all the
    solved runs, so an invalid plan in any run shows; ``runs`` says how many
    runs there were and how many solved."""
    groups: dict[tuple[str, str, str], list[dict]] = {}
    for r in rows:
        groups.setdefault((r["config"], r["domain"], r["problem"]), []).append(r)
    out = []
    for runs in groups.values():
        runs = sorted(runs, key=lambda r: float(r["wall_s"]))
        row = dict(runs[(len(runs) - 1) // 2])
        verdicts = [r["valid"] for r in runs if r["status"] == "solved"]
        bad = [v for v in verdicts if v not in ("yes", "")]
        if row["status"] == "solved" and bad:
            row["valid"] = bad[0]
        row["runs"] = f"{sum(r['status'] == 'solved' for r in runs)}/{len(runs)}"
        out.append(row)
    return out


# ---- summary pieces

INVALID = ("no", "disagree", "no-plan-file")


def fmt(x: float | None, digits: int = 2) -> str:
    return "-" if x is None else f"{x:.{digits}f}"


def solved(r: dict | None) -> bool:
    return r is not None and r["status"] == "solved"


def wall(r: dict) -> float:
    return float(r["wall_s"])


def wall_ratios(by: dict, num: str, den: str,
                subset: list[tuple[str, str]]) -> tuple[list[float], int]:
    """Sorted wall(num) / wall(den) where den solved, and how many of those num
    left unsolved (they count with their wall time, the limit)."""
    ratios = []
    unsolved = 0
    for d, p in subset:
        a, b = by.get((num, d, p)), by.get((den, d, p))
        if a is None or b is None or not solved(b):
            continue
        if not solved(a):
            unsolved += 1
        ratios.append(wall(a) / wall(b))
    return sorted(ratios), unsolved


def config_table(rows: list[dict], configs: list[str]) -> list[str]:
    """Markdown lines: per configuration solved, valid and invalid plans, median
    wall time, plan length and expansions, and the status counts."""
    md = ["| config | problems | solved | valid plans | invalid | median wall s (solved) "
          "| median wall s (all runs) | median plan length | median expansions | statuses |",
          "|---|---|---|---|---|---|---|---|---|---|"]
    for c in configs:
        rs = [r for r in rows if r["config"] == c]
        sol = [r for r in rs if solved(r)]
        valid = sum(r["valid"] == "yes" for r in sol)
        invalid = sum(r["valid"] in INVALID for r in sol)
        lengths = [float(r["plan_length"]) for r in sol if r["plan_length"]]
        exps = [float(r["expansions"]) for r in sol if r["expansions"]]
        counts: dict[str, int] = {}
        for r in rs:
            counts[r["status"]] = counts.get(r["status"], 0) + 1
        st = ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
        md.append(f"| {c} | {len(rs)} | {len(sol)}/{len(rs)} | {valid} | {invalid} | "
                  f"{fmt(median([wall(r) for r in sol]))} | "
                  f"{fmt(median([wall(r) for r in rs]))} | "
                  f"{fmt(median(lengths), 0)} | {fmt(median(exps), 0)} | {st} |")
    return md


def coverage_table(by: dict, configs: list[str], problems: list[tuple[str, str]]) -> list[str]:
    """Markdown lines: solved problems per domain and configuration, and the total."""
    domains = sorted({d for d, _ in problems})
    md = ["| domain | problems | " + " | ".join(configs) + " |",
          "|---|---|" + "---|" * len(configs)]
    for d in domains:
        ps = [p for p in problems if p[0] == d]
        cells = [str(sum(solved(by.get((c, d, p))) for _, p in ps)) for c in configs]
        md.append(f"| {d} | {len(ps)} | " + " | ".join(cells) + " |")
    totals = [str(sum(solved(by.get((c, d, p))) for d, p in problems)) for c in configs]
    md.append(f"| **total** | {len(problems)} | " + " | ".join(totals) + " |")
    return md


# --------------------------------------------------------------------------- small helpers

def write_report(lines: list[str], out: str | Path | None) -> None:
    """Print a Markdown report and, when ``out`` is given, write it there too."""
    text = "\n".join(lines) + "\n"
    if out:
        path = Path(out)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    print(text, end="")


def median(xs: list[float]) -> float | None:
    return statistics.median(xs) if xs else None


def machine_note() -> str:
    """One line about the machine (CPU model, cores, load)."""
    cpu = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = os.getloadavg() if hasattr(os, "getloadavg") else (0, 0, 0)
    return (f"{cpu}, {os.cpu_count()} cores, Python {sys.version.split()[0]}, "
            f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} at start; "
            f"{install_note()}")


def install_note() -> str:
    """How OCPLAN_VENV holds ocplan.  An editable install (pip install -e)
    adds an import hook that every Python process of the venv loads at
    start-up, Fast Downward's driver and translator included: 0.03-0.05 s
    per process here, a large share of a small problem's wall time.  Users
    install regularly, so the committed figures come from regular installs."""
    site = VENV / "lib" / f"python{sys.version_info[0]}.{sys.version_info[1]}" / "site-packages"
    if any(site.glob("__editable__*ocplan*.pth")):
        return f"venv {VENV}: EDITABLE ocplan install (start-up slower for every planner)"
    return f"venv {VENV}: regular install"


def code_version() -> str:
    """The checkout's commit, and whether ocplan/ has uncommitted changes (the
    editable install runs the working tree, which others may edit mid-run)."""
    try:
        head = subprocess.run(["git", "-C", str(REPO_DIR), "rev-parse", "--short", "HEAD"],
                              capture_output=True, text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(REPO_DIR), "status", "--porcelain", "--",
                                "ocplan"], capture_output=True, text=True, timeout=10).stdout
    except (OSError, subprocess.TimeoutExpired):
        return "unknown"
    n = len([line for line in dirty.splitlines() if line.strip()])
    return f"commit {head or '?'}" + (f", {n} uncommitted file(s) under ocplan/" if n else "")


def fresh_copy(problem: Problem, workdir: Path) -> tuple[Path, Path]:
    """Copy domain and problem into workdir (pyperplan writes PROBLEM.soln beside it)."""
    dom = workdir / "domain.pddl"
    prob = workdir / problem.problem_file.name
    shutil.copyfile(problem.domain_file, dom)
    shutil.copyfile(problem.problem_file, prob)
    return dom, prob
