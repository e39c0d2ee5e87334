#!/usr/bin/env python3
"""The FOON-to-PDDL generator's example, solved and validated by ocplan.

The example (github.com/davidpaulius/foon_to_pddl, foon_examples/FOON-pour_water_*.pddl,
GPL-3.0) is not kept in this repository; give a folder holding the two files or a clone
of the repository (read at the pinned commit).  The bytes are checked against the pinned
upstream files, then ``ocplan solve`` and ``ocplan validate`` run on them; Fast Downward
finds the same 2-step plan.

    python bench/foon_example.py --git PATH/TO/foon_to_pddl     # or --dir FOLDER
"""
from __future__ import annotations

import argparse
import hashlib
import subprocess
import sys
import tempfile
from pathlib import Path

COMMIT = "f36a099f800607825466255513ad7057c7c7a877"
FILES = {
    "FOON-pour_water_domain.pddl": "5b44627ab33861c260551de3898191a72cce624c5f6256fb2e6d54bae8da5371",
    "FOON-pour_water_problem.pddl": "43c5e0edba3ebb58a881c337ccb25fc9695238927e59e570857e4765be4ae97d",
}


def fetch(args, dest: Path) -> Path:
    if args.dir:
        return Path(args.dir)
    git_dir = Path(args.git)
    if (git_dir / ".git").exists():
        git_dir = git_dir / ".git"
    for name in FILES:
        out = subprocess.run(["git", "--git-dir", str(git_dir), "show",
                              f"{COMMIT}:foon_examples/{name}"], capture_output=True)
        if out.returncode != 0:
            sys.exit(f"foon_example: {name} not found at {COMMIT} in {git_dir}")
        (dest / name).write_bytes(out.stdout)
    return dest


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    where = ap.add_mutually_exclusive_group(required=True)
    where.add_argument("--git", help="a clone (or bare git dir) of foon_to_pddl")
    where.add_argument("--dir", help="a folder holding the two example files")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = fetch(args, Path(tmp))
        for name, digest in FILES.items():
            path = folder / name
            if not path.is_file():
                sys.exit(f"foon_example: {path} not found")
            if hashlib.sha256(path.read_bytes()).hexdigest() != digest:
                sys.exit(f"foon_example: {path} is not the pinned upstream file ({COMMIT})")
        domain, problem = folder / "FOON-pour_water_domain.pddl", folder / "FOON-pour_water_problem.pddl"
        plan = Path(tmp) / "plan.txt"
        solved = subprocess.run([sys.executable, "-m", "ocplan", "solve", str(problem), "--domain",
                                 str(domain), "--plan-file", str(plan)], capture_output=True, text=True)
        print(solved.stdout + solved.stderr, end="")
        if solved.returncode != 0:
            return solved.returncode
        checked = subprocess.run([sys.executable, "-m", "ocplan", "validate", str(plan), "--domain",
                                  str(domain), "--problem", str(problem)], capture_output=True, text=True)
        print(checked.stdout, end="")
        return checked.returncode


if __name__ == "__main__":
    sys.exit(main())
