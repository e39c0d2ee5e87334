"""The ``ocplan`` console script.

Importing click costs about 25 ms, half the time of ``ocplan solve`` on a
small problem.  So an ``ocplan solve`` made only of well-formed options from
the table below is read here and run without click.  Anything else (--help,
a mistake, an unusual spelling such as ``-qd FILE``, another command) goes to
the click CLI in ``ocplan.cli``, which gives the usual help and messages.
tests/test_entry.py checks that this reader and click read every such
command line alike.
"""
from __future__ import annotations

import atexit
import gc
import math
import os
import sys

# option -> (parameter, kind); kind: "flag", "path", "text", or a float's minimum
# (None: any); the same names, defaults and types as the click command.
_SOLVE_OPTIONS = {
    "--domain": ("domain", "path"), "-d": ("domain", "path"),
    "--search": ("search", "text"), "-s": ("search", "text"),
    "--heuristic": ("heuristic", "text"), "-H": ("heuristic", "text"),
    "--optimal": ("optimal", "flag"),
    "--weight": ("weight", None), "-w": ("weight", None),
    "--time-limit": ("time_limit", 0.0),
    "--memory-limit": ("memory_limit", 1.0),
    "--plan-file": ("plan_file", "path"), "-o": ("plan_file", "path"),
    "--json": ("as_json", "flag"),
    "--validate": ("do_validate", "flag"),
    "--physics": ("physics", "flag"),
    "--raw-plan": ("raw_plan", "flag"),
    "--quiet": ("quiet", "flag"), "-q": ("quiet", "flag"),
}
# Flags default to False, the rest to None, as in the click command.
_DEFAULTS = {param: False if kind == "flag" else None for param, kind in _SOLVE_OPTIONS.values()}


def read_solve_args(args: list[str]) -> dict | None:
    """The parameters of ``ocplan solve ARGS`` (as the click command receives
    them), or None when ARGS is anything but plain, valid solve options."""
    from ocplan.solve_command import usage_problem

    params = dict(_DEFAULTS)
    problem = None
    seen = set()
    i = 0
    while i < len(args):
        token = args[i]
        i += 1
        if not token.startswith("-"):
            if problem is not None:
                return None
            problem = token
            continue
        name, eq, value = token.partition("=")
        spec = _SOLVE_OPTIONS.get(name)
        if spec is None or (eq and not name.startswith("--")):
            return None
        param, kind = spec
        if param in seen:  # click keeps the last; rare enough to leave to click
            return None
        seen.add(param)
        if kind == "flag":
            if eq:
                return None
            params[param] = True
            continue
        if not eq:
            if i == len(args):
                return None
            value = args[i]
            i += 1
        if not value or value.startswith("-"):
            return None
        if kind == "text":
            params[param] = value
        elif kind == "path":
            if os.path.isdir(value):
                return None
            params[param] = value
        else:
            try:
                number = float(value)
            except ValueError:
                return None
            if not math.isfinite(number) or (kind is not None and number < kind):
                return None
            params[param] = number
    if problem is None or os.path.isdir(problem):
        return None
    params["problem"] = problem
    if usage_problem(**params):
        return None
    return params


def main(argv: list[str] | None = None) -> None:
    """Console entry point: exits with the command's documented code."""
    own = argv is None  # this process ends with the command
    if own:
        # The interpreter's last garbage collection over everything imported
        # and searched (6 ms on a trivial problem, more after a big search)
        # would free nothing the OS won't.
        atexit.register(gc.freeze)
    args = sys.argv[1:] if own else list(argv)
    solving = args[:1] == ["solve"]
    params = read_solve_args(args[1:]) if solving else None
    if params is None and not (own and solving):
        from ocplan.cli import main as click_main

        click_main(args)
        return
    if own:
        from ocplan import solve_command

        solve_command.OWN_PROCESS = True
    if params is not None:
        from ocplan.solve_command import guarded, run_solve

        code = guarded(lambda: run_solve(**params))
    else:  # ocplan solve, read by click
        from ocplan.cli import main as click_main

        try:
            click_main(args)
            code = 0
        except SystemExit as stop:
            if not isinstance(stop.code, int):
                raise
            code = stop.code
    if not own:
        sys.exit(code)
    # ocplan solve has written all: end without the interpreter's
    # finalization, which frees every object one by one (seconds after a big
    # task, or after an instantiation stopped at its limit: ocplan.api keeps
    # that stage's data rather than free it before answering).  Other commands
    # end as usual: they may have atexit work (a Dask cluster's shutdown).
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe: nothing more to say
            pass
    os._exit(code)


if __name__ == "__main__":
    main()
