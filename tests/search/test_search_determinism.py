"""The same plan under every PYTHONHASHSEED (default and optimal configurations)."""
import os
import subprocess
import sys

SCRIPT = """
import sys
from ocplan.pddl import parse_domain_file, parse_problem_file
from ocplan.search import solve_task
from ocplan.task.instantiate import instantiate
task = instantiate(parse_domain_file(sys.argv[1]), parse_problem_file(sys.argv[2]))
for search, h in [("lazy_gbfs", "hff"), ("gbfs", "hff"), ("astar", "lmcut")]:
    r = solve_task(task, search, h)
    print(search, h, r.status.value, " ".join(str(s) for s in r.plan.steps))
"""


def test_plans_do_not_depend_on_the_hash_seed(ipc_dir):
    domain, problem = ipc_dir / "depot" / "domain.pddl", ipc_dir / "depot" / "p02.pddl"
    outputs = set()
    for seed in ("0", "1", "12345"):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        out = subprocess.run([sys.executable, "-c", SCRIPT, str(domain), str(problem)],
                             env=env, capture_output=True, text=True, timeout=120)
        assert out.returncode == 0, out.stderr
        outputs.add(out.stdout)
    assert len(outputs) == 1
    assert outputs.pop().count("solved") == 3
