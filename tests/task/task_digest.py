"""``python task_digest.py IPC_DIR``: prints one SHA-256 line per task, over
every fact, operator (with ids), initial state and goal.  Run by the
determinism test under several PYTHONHASHSEED values."""
from __future__ import annotations

import hashlib
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from ocplan.pddl import parse_domain_file, parse_problem_file  # noqa: E402
from ocplan.task.instantiate import instantiate  # noqa: E402
from task_oc_like import oc_like  # noqa: E402

IPC_PROBLEMS = ["grid/p02", "logistics00/p06", "mprime/p03", "satellite/p03", "childsnack-opt14-strips/p02",
                "termes-opt18-strips/p01"]


def digest(task) -> str:
    h = hashlib.sha256()
    h.update(repr(task.facts).encode())
    for o in task.operators:
        h.update(repr((o.name, o.args, o.pre, o.pre_neg, o.add, o.delete, o.cost)).encode())
    h.update(repr((task.init, task.goal, task.goal_neg, task.unit_cost)).encode())
    return h.hexdigest()


def main(ipc_dir: str) -> None:
    d, p = oc_like(4)
    print("oc-like", digest(instantiate(d, p)))
    paper = HERE.parents[1] / "domains" / "oc"
    if (paper / "paper-16.pddl").exists():  # the typed paper domain: invariants proved on schemas
        dom = parse_domain_file(paper / "domain.pddl")
        print("oc/paper-16", digest(instantiate(dom, parse_problem_file(paper / "paper-16.pddl", dom))))
    for name in IPC_PROBLEMS:
        dom_name, prob = name.split("/")
        dom = parse_domain_file(Path(ipc_dir) / dom_name / "domain.pddl")
        problem = parse_problem_file(Path(ipc_dir) / dom_name / f"{prob}.pddl", dom)
        print(name, digest(instantiate(dom, problem)),
              digest(instantiate(dom, problem, prune_irrelevant=True)))


if __name__ == "__main__":
    main(sys.argv[1])
