"""--time-limit holds in instantiation, search and post-processing (ocplan.timelimit)."""
import signal
import sys
import time

import pytest

from ocplan.api import solve
from ocplan.pddl.parser import parse_domain, parse_problem
from ocplan.search.result import Status
from ocplan.timelimit import OutOfTime, time_limit

# Grounding this takes far longer than the limits below: 40 objects, a
# five-parameter action that any combination satisfies.
DOMAIN = """(define (domain big) (:predicates (o ?x) (done ?a ?b ?c ?d ?e))
  (:action make :parameters (?a ?b ?c ?d ?e)
    :precondition (and (o ?a) (o ?b) (o ?c) (o ?d) (o ?e)) :effect (done ?a ?b ?c ?d ?e)))"""


def big_problem(n=40):
    objects = " ".join(f"x{i}" for i in range(n))
    init = " ".join(f"(o x{i})" for i in range(n))
    return f"(define (problem big) (:domain big) (:objects {objects}) (:init {init}) " \
           f"(:goal (done x0 x1 x2 x3 x4)))"


def big_problem_file(tmp_path, n=40):
    """``big_problem(n)`` as p.pddl with its domain beside it."""
    (tmp_path / "domain.pddl").write_text(DOMAIN)
    problem = tmp_path / "p.pddl"
    problem.write_text(big_problem(n))
    return problem


def test_instantiation_stops_at_the_time_limit():
    domain = parse_domain(DOMAIN)
    problem = parse_problem(big_problem(), "p", domain)
    t = time.perf_counter()
    result = solve(problem, domain, time_limit=0.5)
    assert time.perf_counter() - t < 2.0
    assert result.status is Status.TIMEOUT and result.plan is None
    assert result.statistics["stopped_in"] == "instantiation"


def test_block_limit_restores_the_previous_handler():
    before = signal.getsignal(signal.SIGALRM)
    with pytest.raises(OutOfTime):
        with time_limit(0.05):
            while True:
                pass
    assert signal.getsignal(signal.SIGALRM) is before
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)
    with time_limit(None):  # no limit: nothing installed
        assert signal.getsignal(signal.SIGALRM) is before


def test_a_solvable_problem_within_the_limit_is_solved():
    domain = parse_domain(DOMAIN)
    problem = parse_problem(big_problem(5), "p", domain)
    result = solve(problem, domain, time_limit=30)
    assert result.status is Status.SOLVED and len(result.plan) == 1
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)


def test_a_search_stopped_by_the_backstop_keeps_its_counts(monkeypatch):
    """A search that does not return by its limit (one long heuristic call or tree
    compilation) is stopped by the timer: its counts come from its progress reports."""
    import ocplan.search.policy as policy

    def stuck(task, *args, progress=None, **kwargs):
        for seconds, expanded in ((1.0, 100), (2.0, 200), (0.5, 50)):  # two phases: 200, then 50 so far
            progress({"expanded": expanded, "generated": 3 * expanded, "evaluated": expanded,
                      "states": expanded, "seconds": seconds})
        while True:
            pass

    monkeypatch.setattr(policy, "run_configuration", stuck)
    domain = parse_domain(DOMAIN)
    seen = []
    result = solve(parse_problem(big_problem(5), "p", domain), domain, time_limit=0.5, progress=seen.append)
    assert result.status is Status.TIMEOUT
    stats = result.statistics
    assert (stats["expanded"], stats["generated"], stats["stopped_in"]) == (250, 750, "search")
    assert len(seen) == 3  # the caller's callback still gets every report
    assert result.config == {"search": "default", "heuristic": None}  # what was asked for


def test_a_heuristic_set_up_is_stopped_at_the_memory_limit(monkeypatch):
    """The search stage's timer reads the memory too: a set-up that allocates
    without budget checks (landmark tables, compiled trees) ends as MEMOUT
    within a few ticks of the limit."""
    import ocplan.search.policy as policy
    from ocplan.search.budget import peak_rss_mb

    def greedy_set_up(task, *args, **kwargs):
        hoard = []
        while True:
            hoard.append(bytearray(2 ** 20))  # 1 MiB at a time, touched
            hoard[-1][::4096] = b"x" * 256
            time.sleep(0.002)  # at most 25 MiB between two 50 ms readings

    monkeypatch.setattr(policy, "run_configuration", greedy_set_up)
    domain = parse_domain(DOMAIN)
    limit = peak_rss_mb() + 80
    result = solve(parse_problem(big_problem(5), "p", domain), domain, memory_limit_mb=limit,
                   time_limit=30)  # (without the memory reading, a TIMEOUT)
    assert result.status is Status.MEMOUT and result.statistics["stopped_in"] == "search"
    assert peak_rss_mb() < limit + 60
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)


def test_an_expiry_that_is_swallowed_comes_again():
    """Python drops an exception raised inside a finalizer; the timer repeats,
    so the block still ends."""
    t = time.perf_counter()
    with pytest.raises(OutOfTime):
        with time_limit(0.1):
            try:
                while True:
                    pass
            except OutOfTime:
                pass  # as "Exception ignored in __del__" would
            while True:
                pass
    assert time.perf_counter() - t < 2.0
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)


def test_parsing_stops_at_the_time_limit(tmp_path):
    """A problem file of megabytes parses for seconds: the limit holds there too,
    in the API and on the command line (exit 20, one line saying where)."""
    import subprocess

    from ocplan import exitcodes

    (tmp_path / "domain.pddl").write_text(DOMAIN)
    facts = " ".join(f"(o x{i})" for i in range(300_000))  # about 4 MB
    objects = " ".join(f"x{i}" for i in range(300_000))
    problem = tmp_path / "p.pddl"
    problem.write_text(f"(define (problem big) (:domain big) (:objects {objects}) "
                       f"(:init {facts}) (:goal (done x0 x1 x2 x3 x4)))")
    t = time.perf_counter()
    result = solve(problem, time_limit=0.3)
    assert time.perf_counter() - t < 1.5
    assert result.status is Status.TIMEOUT and result.plan is None
    assert result.statistics["stopped_in"] == "parsing"
    assert result.domain_file == str(tmp_path / "domain.pddl")
    run = subprocess.run([sys.executable, "-m", "ocplan", "solve", "--time-limit", "0.3",
                          str(problem)], capture_output=True, text=True, timeout=60)
    assert run.returncode == exitcodes.TIMEOUT, run.stderr
    assert "time limit reached during parsing" in run.stderr
    assert "Traceback" not in run.stderr


def test_the_timer_never_interrupts_its_own_exit():
    """The repeat can fire while a stopped block unwinds; on the way into the
    block's __exit__ it must not raise, or the timer would outlive the block."""
    class Frame:
        def __init__(self, code):
            self.f_code = code

    with time_limit(0.1):
        expire = signal.getsignal(signal.SIGALRM)
        signal.setitimer(signal.ITIMER_REAL, 0)  # the handler is called by hand below
        time.sleep(0.15)  # past the limit
        expire(signal.SIGALRM, Frame(time_limit.__exit__.__code__))  # no exception
        with pytest.raises(OutOfTime):
            expire(signal.SIGALRM, Frame(test_the_timer_never_interrupts_its_own_exit.__code__))
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)


def test_instantiation_stops_at_the_memory_limit(tmp_path):
    """--memory-limit holds in instantiation as in the search: MEMOUT (exit 21),
    stopped where it was, long before the grounding would end.  In a fresh
    process: the peak is the process's, and in this one earlier tests may
    have freed hundreds of MB below it, which the grounding would first fill
    (a table doubling there once overshot the bound by 13 MB)."""
    import json
    import subprocess

    problem = big_problem_file(tmp_path)
    code = ("import json, signal, sys, time\n"
            "from ocplan.api import solve\n"
            "from ocplan.search.budget import peak_rss_mb\n"
            "limit = peak_rss_mb() + 60\n"
            "t = time.perf_counter()\n"
            "result = solve(sys.argv[1], memory_limit_mb=limit)\n"
            "print(json.dumps([time.perf_counter() - t, result.status.value,\n"
            "                  result.plan is None, result.statistics['stopped_in'],\n"
            "                  signal.getitimer(signal.ITIMER_REAL), peak_rss_mb(), limit]))\n")
    run = subprocess.run([sys.executable, "-c", code, str(problem)],
                         capture_output=True, text=True, timeout=120)
    seconds, status, no_plan, stopped_in, timer, peak, limit = json.loads(run.stdout)
    assert seconds < 20
    assert status == Status.MEMOUT.value and no_plan
    assert stopped_in == "instantiation"
    assert tuple(timer) == (0.0, 0.0)
    assert peak < limit + 100  # stopped within a few ticks of the limit


@pytest.mark.skipif(not hasattr(signal, "setitimer"), reason="POSIX resource limits")
def test_running_out_of_memory_is_a_memout_not_a_crash(tmp_path):
    """Memory that runs out under the process's own limit (``ulimit -v``, a
    batch system's cap) is reported as the memory limit reached, with exit 21
    and one line, where Python raises MemoryError (it was an "internal error",
    exit 70)."""
    import resource
    import subprocess

    problem = big_problem_file(tmp_path)
    cap = 600 * 2 ** 20  # address space: the grounding needs about 1.5 GB

    def limit_memory():
        resource.setrlimit(resource.RLIMIT_AS, (cap, cap))

    run = subprocess.run([sys.executable, "-m", "ocplan", "solve", str(problem)],
                         capture_output=True, text=True, timeout=120, preexec_fn=limit_memory)
    assert run.returncode == 21, run.stderr
    assert "memory limit reached during instantiation" in run.stderr
    assert "Traceback" not in run.stderr and "internal error" not in run.stderr


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_DATA as on Linux")
def test_the_hard_memory_cap_stops_one_big_allocation():
    """cap_process_memory (ocplan's own process under --memory-limit): an
    allocation the 50 ms timer could only see afterwards fails at once."""
    import subprocess

    code = ("from ocplan.timelimit import cap_process_memory\n"
            "from ocplan.search.budget import peak_rss_mb\n"
            "limit = peak_rss_mb() + 100\n"
            "cap_process_memory(limit)\n"
            "room = bytearray(60 * 2 ** 20)\n"  # within the limit: allowed
            "try:\n"
            "    bytearray(200 * 2 ** 20)\n"
            "except MemoryError:\n"
            "    print('capped', peak_rss_mb() < limit)\n")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert run.stdout.split() == ["capped", "True"], run.stdout + run.stderr


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_DATA as on Linux")
def test_the_hard_memory_cap_is_lifted_after_its_block():
    """process_memory_capped: the cap holds for the solve only (what follows,
    such as a PyBullet validation, runs without it)."""
    import subprocess

    code = ("from ocplan.timelimit import process_memory_capped\n"
            "from ocplan.search.budget import peak_rss_mb\n"
            "with process_memory_capped(peak_rss_mb() + 100):\n"
            "    try:\n"
            "        bytearray(200 * 2 ** 20)\n"
            "    except MemoryError:\n"
            "        print('capped')\n"
            "print('lifted', len(bytearray(200 * 2 ** 20)) == 200 * 2 ** 20)\n")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert run.stdout.split() == ["capped", "lifted", "True"], run.stdout + run.stderr


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_DATA as on Linux")
@pytest.mark.parametrize("spelling", [["--memory-limit", "500"],
                                      # an option given twice: read by click (the last wins)
                                      ["--memory-limit", "900", "--memory-limit", "500"]],
                         ids=["quick-reader", "click"])
def test_the_command_caps_its_solve_however_the_options_are_spelled(tmp_path, spelling):
    """The console script sets the hard cap (limit + max(16 MiB, 5 %)) for the
    solve whether its own reader or click read the options, and lifts it after."""
    import subprocess

    from ocplan.entry import read_solve_args

    problem = big_problem_file(tmp_path, 5)
    assert (read_solve_args([*spelling, str(problem)]) is None) == (len(spelling) > 2)
    code = ("import resource, sys\n"
            "from ocplan import api, entry\n"
            "real = api.solve\n"
            "def spy(*args, **kwargs):\n"
            "    print('cap', resource.getrlimit(resource.RLIMIT_DATA)[0] // 2 ** 20,\n"
            "          file=sys.stderr)\n"
            "    return real(*args, **kwargs)\n"
            "api.solve = spy\n"
            "sys.argv = ['ocplan', 'solve', '--quiet', *sys.argv[1:]]\n"
            "entry.main()\n")
    run = subprocess.run([sys.executable, "-c", code, *spelling, str(problem)],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert run.stderr.split() == ["cap", "525"], run.stderr


def test_the_command_stops_a_grounding_near_its_memory_limit(tmp_path):
    """ocplan solve --memory-limit M on a grounding that would take 1.5 GB: exit 21
    and a peak within the hard cap's slack of M (the timer alone once let it
    reach M + 37 MiB)."""
    import json
    import subprocess

    from ocplan.timelimit import HARD_CAP_SLACK_MB

    problem = big_problem_file(tmp_path)
    limit = 150
    # Started from a small process: a child's ru_maxrss starts at its parent's
    # resident memory (Linux), and this test process may hold hundreds of MB.
    code = ("import json, os, subprocess, sys\n"
            "p = subprocess.Popen([sys.executable, '-m', 'ocplan', 'solve', '--memory-limit',\n"
            "                      sys.argv[1], sys.argv[2]], stdout=subprocess.DEVNULL,\n"
            "                     stderr=subprocess.PIPE, text=True)\n"
            "err = p.stderr.read()\n"
            "_, status, usage = os.wait4(p.pid, 0)\n"
            "print(json.dumps([os.waitstatus_to_exitcode(status), usage.ru_maxrss, err]))\n")
    run = subprocess.run([sys.executable, "-c", code, str(limit), str(problem)],
                         capture_output=True, text=True, timeout=120)
    code, peak_kb, err = json.loads(run.stdout)
    assert code == 21, err
    assert "memory limit reached during instantiation" in err
    assert peak_kb / 1024 <= limit + HARD_CAP_SLACK_MB + 8, peak_kb


def test_a_memory_limit_counts_the_process_not_its_parent(tmp_path):
    """Started by a process holding 300 MB, ``ocplan solve --memory-limit 200``
    solves a small problem: the peak is the process's own (Linux keeps
    ru_maxrss across exec, so it read the parent's 300 MB and stopped at once),
    and so is the peak its statistics report."""
    import json
    import subprocess

    problem = big_problem_file(tmp_path, 5)
    code = ("import subprocess, sys\n"
            "held = bytearray(300 * 2 ** 20)\n"
            "run = subprocess.run([sys.executable, '-m', 'ocplan', 'solve', '--json',\n"
            "                      '--memory-limit', '200', sys.argv[1]],\n"
            "                     preexec_fn=lambda: None)\n"  # fork (not vfork): the hardest case
            "sys.exit(run.returncode)\n")
    run = subprocess.run([sys.executable, "-c", code, str(problem)],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    peak = json.loads(run.stdout)["statistics"]["peak_memory_mb"]
    assert 5 < peak < 200, peak


def test_a_memory_limit_already_exceeded_stops_at_once():
    from ocplan.search.budget import peak_rss_mb
    from ocplan.timelimit import OutOfMemoryLimit

    with pytest.raises(OutOfMemoryLimit):
        with time_limit(None, peak_rss_mb() / 2):
            pass
    with time_limit(None, peak_rss_mb() + 1000):  # room left: the block runs
        x = sum(range(1000))
    assert x == 499500 and signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)


def test_the_command_ends_soon_after_a_stopped_instantiation(tmp_path):
    """Within the limit's allowance (T + 0.5 s): ocplan's own process does not
    free the stopped grounding (about 400 MB after 3 s: 0.9 s to free) before
    it exits."""
    import json
    import subprocess

    problem = big_problem_file(tmp_path)
    t = time.perf_counter()
    run = subprocess.run([sys.executable, "-m", "ocplan", "solve", "--time-limit", "3", "--json",
                          str(problem)], capture_output=True, text=True, timeout=60)
    wall = time.perf_counter() - t
    stats = json.loads(run.stdout.strip().splitlines()[-1])["statistics"]
    assert run.returncode == 20 and stats["stopped_in"] == "instantiation"
    assert wall < 3.5, wall
