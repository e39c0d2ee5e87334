"""The issue's target: a task with about 20,000 reachable ground operators
(the paper's six-parameter pick/place schemas, four blocks) instantiates in at
most 1 s of whole-process time, parsing included.  CPU time is asserted,
because wall time on a shared 2-core machine depends on the neighbours."""
import resource
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ocplan.task.instantiate import instantiate

from task_oc_like import oc_like, oc_like_pddl

ROOT = Path(__file__).resolve().parents[2]

SCRIPT = """
import sys
from ocplan.pddl import parse_domain_file, parse_problem_file
from ocplan.task.instantiate import instantiate
d = parse_domain_file(sys.argv[1]); p = parse_problem_file(sys.argv[2], d)
t = instantiate(d, p)
print(t.stats.reachable_operators, len(t.operators), t.n_facts)
"""


def whole_process(domain_file: Path, problem_file: Path) -> tuple[list[str], float, float]:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", SCRIPT, str(domain_file), str(problem_file)],
                         capture_output=True, text=True, timeout=60)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    assert out.returncode == 0, out.stderr
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return out.stdout.split(), cpu, wall


def test_oc_like_counts_and_in_process_time():
    d, p = oc_like(4)
    start = time.process_time()
    task = instantiate(d, p)
    cpu = time.process_time() - start
    # 18,240 operators, as Fast Downward's translator keeps on this task;
    # 27,378 relaxed-reachable ones without mutex pruning
    assert (task.stats.reachable_operators, len(task.operators), task.n_facts) == (18240, 18240, 263)
    assert cpu < 1.0, f"{cpu:.2f} s CPU"


def test_oc_like_whole_process_under_one_second(tmp_path):
    dom, prob = oc_like_pddl(4)
    (tmp_path / "domain.pddl").write_text(dom)
    (tmp_path / "p.pddl").write_text(prob)
    counts, cpu, wall = whole_process(tmp_path / "domain.pddl", tmp_path / "p.pddl")
    assert counts == ["18240", "18240", "263"]
    assert cpu < 1.0, f"{cpu:.2f} s CPU ({wall:.2f} s wall)"


@pytest.mark.parametrize("encoding", ["oc", "hybrid"])
def test_paper_domains_whole_process_under_one_second(encoding):
    domain_file = ROOT / "domains" / encoding / "domain.pddl"
    problem_file = ROOT / "domains" / encoding / "paper-16.pddl"
    counts, cpu, wall = whole_process(domain_file, problem_file)
    assert int(counts[1]) > 1000
    assert cpu < 1.0, f"{cpu:.2f} s CPU ({wall:.2f} s wall)"
