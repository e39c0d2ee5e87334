"""The ``ocplan`` command.  Thin: each command parses its options, calls the
Python API, prints the result and exits with a documented code
(``ocplan.exitcodes``).  Sub-commands that need numpy or pybullet are imported
only when they run, so ``ocplan solve`` starts fast."""
from __future__ import annotations

import atexit
import gc
import importlib
import os
import sys
import time

import click

from ocplan import exitcodes
from ocplan.errors import InputError, OcplanError

# name -> ("module:attribute" of a click command, imported on first use; its
# one-line help, so that --help imports nothing).
_LAZY_COMMANDS = {
    "validate": ("ocplan.validate.command:validate_command",
                 "Validate a plan: symbolically (VAL semantics), and in PyBullet with --physics."),
    "ground": ("ocplan.grounding.commands:ground",
               "Write the object-centered initial state of a scene, using trained GMM models."),
    "train-grounding": ("ocplan.grounding.commands:train_grounding",
                        "Train the GMM predicate models on simulated scenes."),
}
_LAZY_GENERATE = {
    "stacking": ("ocplan.generate:stacking_command",
                 "Random stacking problems (the paper's benchmark) with their scenes."),
}
_LAZY_EXPERIMENT = {
    "scalability": ("ocplan.experiments.scalability:scalability_command",
                    "The stacking scalability experiment: oc against hybrid."),
    "grounding": ("ocplan.grounding.commands:experiment_grounding",
                  "The symbol-grounding experiment: online GMM against KDE."),
}


class _LazyGroup(click.Group):
    def __init__(self, *args, lazy: dict[str, tuple[str, str]] | None = None, **kwargs):
        super().__init__(*args, **kwargs)
        self._lazy = lazy or {}

    def list_commands(self, ctx):
        return sorted(set(super().list_commands(ctx)) | set(self._lazy))

    def format_commands(self, ctx, formatter):
        rows = []
        for name in self.list_commands(ctx):
            if name in self._lazy:
                rows.append((name, self._lazy[name][1]))
            else:
                rows.append((name, self.commands[name].get_short_help_str(limit=70)))
        with formatter.section("Commands"):
            formatter.write_dl(rows)

    def get_command(self, ctx, name):
        if name in self._lazy:
            module, attr = self._lazy[name][0].split(":")
            try:
                return getattr(importlib.import_module(module), attr)
            except (ImportError, AttributeError) as e:
                raise click.ClickException(f"command {name!r} is not available: {e}") from None
        return super().get_command(ctx, name)


@click.group(cls=_LazyGroup, lazy=_LAZY_COMMANDS,
             context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="ocplan")
def cli() -> None:
    """ocplan: object-centered manipulation planning (PDDL planner, validator, symbol grounding).

    Exit codes: 0 success; 1 invalid plan; 2 input or usage error; 3 unsupported
    PDDL feature; 10 proven unsolvable; 11 no plan found (not proven); 20 time
    limit; 21 memory limit; 70 internal error.
    """


@cli.group(cls=_LazyGroup, lazy=_LAZY_GENERATE)
def generate() -> None:
    """Generate planning problems (the paper's stacking benchmark)."""


@cli.group(cls=_LazyGroup, lazy=_LAZY_EXPERIMENT)
def experiment() -> None:
    """Run the paper's experiments."""


# --------------------------------------------------------------------------- solve

_STATUS_EXIT = {
    "solved": exitcodes.SUCCESS,
    "solved-optimally": exitcodes.SUCCESS,
    "unsolvable": exitcodes.UNSOLVABLE,
    "unsolved": exitcodes.UNSOLVED_INCOMPLETE,
    "timeout": exitcodes.TIMEOUT,
    "memout": exitcodes.MEMOUT,
}


class _Progress:
    """A one-line progress display on stderr, only when stderr is a terminal and
    the search has run for more than a second."""

    def __init__(self, enabled: bool):
        self.enabled = enabled and sys.stderr.isatty()
        self.start = time.perf_counter()
        self.shown = False

    def __call__(self, info: dict) -> None:
        if not self.enabled:
            return
        elapsed = time.perf_counter() - self.start
        if elapsed < 1.0:
            return
        parts = [f"{k} {v}" for k, v in info.items()]
        sys.stderr.write(f"\r[{elapsed:7.1f} s] " + ", ".join(parts) + "\033[K")
        sys.stderr.flush()
        self.shown = True

    def close(self) -> None:
        if self.shown:
            sys.stderr.write("\n")


def _may_overwrite_plan_file(path: str) -> bool:
    """An existing file is replaced only if it is itself a plan (checked before solving)."""
    from ocplan.pddl.plans import read_plan_file

    if not os.path.exists(path):
        return False
    try:
        read_plan_file(path)
    except OcplanError:
        raise InputError("exists and is not a plan file: not overwritten", source=path) from None
    return True


def _write_plan_file(path: str, result, overwrite: bool) -> None:
    from ocplan.pddl.plans import write_plan_file

    write_plan_file(path, result.plan.steps, result.cost, result.unit_cost,
                    result.domain_file, result.problem_file, overwrite=overwrite)


@cli.command()
@click.argument("problem", type=click.Path(dir_okay=False))
@click.option("--domain", "-d", type=click.Path(dir_okay=False),
              help="Domain file (default: domain.pddl beside PROBLEM, the IPC per-problem "
                   "names, else the shipped library by the problem's :domain).")
@click.option("--search", "-s", default=None,
              help="astar, wastar, gbfs, lazy_gbfs, bfs or ucs (default lazy_gbfs; astar with "
                   "--optimal).")
@click.option("--heuristic", "-H", default=None,
              help="blind, goalcount, hmax, hadd, hff or lmcut (default hff; lmcut with --optimal).")
@click.option("--optimal", is_flag=True,
              help="Prove optimality: A* with symmetry reduction and LM-cut (blind first where "
                   "LM-cut is costly).")
@click.option("--weight", "-w", type=float, default=None,
              help="Weight of h for astar/wastar (weighted A* when > 1; wastar's default is 5).")
@click.option("--time-limit", type=click.FloatRange(min=0), default=None, help="Seconds.")
@click.option("--memory-limit", type=click.FloatRange(min=1), default=None, help="MiB.")
@click.option("--plan-file", "-o", type=click.Path(dir_okay=False),
              help="Also write the plan to this file (with a header naming its domain and problem).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object instead of text.")
@click.option("--validate", "do_validate", is_flag=True,
              help="Validate the plan found (symbolically).")
@click.option("--physics", is_flag=True, help="With --validate: also replay it in PyBullet.")
@click.option("--raw-plan", is_flag=True,
              help="Keep the plan as the search found it (no post-processing).")
@click.option("--quiet", "-q", is_flag=True, help="No statistics on stderr.")
def solve(problem, domain, search, heuristic, optimal, weight, time_limit, memory_limit,
          plan_file, as_json, do_validate, physics, raw_plan, quiet):
    """Solve PROBLEM and print the plan in IPC format.

    The plan goes to stdout, one (action arg ...) per line, then a cost line;
    statistics go to stderr.
    """
    from ocplan import api

    if physics and not do_validate:
        raise click.UsageError("--physics needs --validate")
    if weight is not None and weight < 1:
        raise click.UsageError("--weight must be at least 1")
    if optimal and weight not in (None, 1):
        raise click.UsageError("--optimal cannot be combined with --weight (weighted A* is not optimal)")
    overwrite = _may_overwrite_plan_file(plan_file) if plan_file else False
    progress = _Progress(not quiet and not as_json)
    try:
        result = api.solve(problem, domain, search=search, heuristic=heuristic, optimal=optimal,
                           weight=weight, time_limit=time_limit, memory_limit_mb=memory_limit,
                           progress=progress, eliminate=not raw_plan)
    finally:
        progress.close()
    verdict = None
    if do_validate and result.plan is not None:
        from ocplan.validate import validate_solution

        verdict = validate_solution(result, physics=physics)
    if plan_file and result.plan is not None:
        _write_plan_file(plan_file, result, overwrite)

    code = _STATUS_EXIT[result.status.value]
    if verdict is not None and not verdict.valid:
        code = exitcodes.PLAN_INVALID
    if as_json:
        out = result.to_json()
        if verdict is not None:
            out["validation"] = verdict.to_json()
        import json

        click.echo(json.dumps(out))
        sys.exit(code)

    stats = result.statistics
    if result.plan is not None:
        from ocplan.pddl.plans import format_plan

        click.echo(format_plan(result.plan.steps, result.cost, result.unit_cost), nl=False)
    if not quiet:
        err = lambda s: click.echo(s, err=True)  # noqa: E731
        err(f"; domain: {result.domain_file}")
        err("; configuration: " + " + ".join(
            str(v) if k in ("search", "heuristic") else f"{k}={v}"
            for k, v in result.config.items() if v is not None))
        err(f"; instantiation: {stats['instantiate_s']:.3f} s, {stats['facts']} facts, "
            f"{stats['operators']} operators (parsing {stats['parse_s']:.3f} s)")
        err(f"; search: {stats['search_s']:.3f} s, {stats['expanded']} expanded, "
            f"{stats['generated']} generated, {stats['evaluated']} evaluated")
        if result.plan is not None:
            kind = "optimal" if result.optimal else "not proven optimal"
            raw = stats.get("plan_length_before_elimination")
            shortened = f", {raw} before post-processing" if raw else ""
            err(f"; plan: {len(result.plan)} steps, cost {result.cost} ({kind}{shortened})")
        else:
            err(f"; no plan: {_NO_PLAN[result.status.value]}")
        if verdict is not None:
            err(verdict.summary())
    sys.exit(code)


_NO_PLAN = {
    "unsolvable": "proven unsolvable (the reachable state space holds no goal state)",
    "unsolved": "search ended without a plan (unsolvability not proven)",
    "timeout": "time limit reached",
    "memout": "memory limit reached",
}


# --------------------------------------------------------------------------- small tools

@cli.command("instantiate")
@click.argument("problem", type=click.Path(dir_okay=False))
@click.option("--domain", "-d", type=click.Path(dir_okay=False))
def instantiate_cmd(problem, domain):
    """Instantiate PROBLEM and print the fact and operator counts."""
    from ocplan import api

    t0 = time.perf_counter()
    task = api.instantiate(domain, problem)
    seconds = time.perf_counter() - t0
    for key, value in (task.stats.as_dict() if task.stats else {}).items():
        if key != "instantiate_s":
            click.echo(f"{key}: {value}")
    click.echo(f"seconds (parsing included): {seconds:.3f}")


@cli.command("parse")
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--domain", "-d", type=click.Path(dir_okay=False),
              help="For a problem file: check it against this domain.")
def parse_cmd(file, domain):
    """Parse a domain or problem FILE and print it in canonical form."""
    from ocplan.pddl import parse_domain_file, parse_problem_file, read_domain_name
    from ocplan.pddl.writer import write_domain, write_problem

    if read_domain_name(file) is not None:  # it has (:domain ...): a problem
        dom = parse_domain_file(domain) if domain else None
        click.echo(write_problem(parse_problem_file(file, dom)), nl=False)
    else:
        click.echo(write_domain(parse_domain_file(file)), nl=False)


# --------------------------------------------------------------------------- entry point

def main(argv: list[str] | None = None) -> None:
    """Console entry point: user errors print one line and exit with their code."""
    if argv is None:
        # The process ends with the command: the interpreter's last garbage
        # collection over everything imported and searched (6 ms on a trivial
        # problem, more after a big search) would free nothing the OS won't.
        atexit.register(gc.freeze)
    try:
        cli.main(args=argv, prog_name="ocplan", standalone_mode=False)
    except click.exceptions.Exit as e:
        sys.exit(e.exit_code)
    except click.ClickException as e:
        e.show()
        sys.exit(exitcodes.INPUT_ERROR)
    except click.exceptions.Abort:
        click.echo("aborted", err=True)
        sys.exit(130)
    except OcplanError as e:
        click.echo(str(e), err=True)
        sys.exit(e.exit_code)
    except KeyboardInterrupt:
        click.echo("interrupted", err=True)
        sys.exit(130)
    except BrokenPipeError:
        sys.exit(0)
    except Exception as e:  # a bug: say so in one line; OCPLAN_DEBUG=1 shows the traceback
        if os.environ.get("OCPLAN_DEBUG"):
            raise
        click.echo(f"ocplan: internal error: {type(e).__name__}: {e} "
                   f"(this is a bug; rerun with OCPLAN_DEBUG=1 for details)", err=True)
        sys.exit(exitcodes.INTERNAL_ERROR)
    sys.exit(0)


if __name__ == "__main__":
    main()
