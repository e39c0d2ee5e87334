"""The ``ocplan`` command.  Thin: each command parses its options, calls the
Python API, prints the result and exits with a documented code
(``ocplan.exitcodes``).  Sub-commands that need numpy or pybullet are imported
only when they run.  The console script (``ocplan.entry``) runs a plain
``ocplan solve`` without this module, and so without click."""
from __future__ import annotations

import importlib
import os
import sys
import time

import click

from ocplan import exitcodes
from ocplan.solve_command import guarded

# name -> ("module:attribute" of a click command, imported on first use; its
# one-line help, so that --help imports nothing).
_LAZY_COMMANDS = {
    "validate": ("ocplan.validate.command:validate_command",
                 "Validate a plan: symbolically (VAL semantics), and in PyBullet with --physics."),
    "ground": ("ocplan.grounding.commands:ground",
               "Write the object-centered initial state of a scene, using trained GMM models."),
    "train-grounding": ("ocplan.grounding.commands:train_grounding",
                        "Train the GMM predicate models on simulated scenes."),
    "plan-scene": ("ocplan.pipeline_command:plan_scene_command",
                   "Scene to checked plan: ground, solve, validate (and replay in PyBullet)."),
}
_LAZY_EXPERIMENT = {
    "scalability": ("ocplan.experiments.scalability:scalability_command",
                    "The stacking scalability experiment: oc against hybrid."),
    "grounding": ("ocplan.grounding.commands:experiment_grounding",
                  "The symbol-grounding experiment: online GMM against KDE."),
    "report": ("ocplan.experiments.report:report_command",
               "The paper's claims against the experiments' outputs, as a markdown document."),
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


@cli.group()
def generate() -> None:
    """Generate planning problems (the paper's stacking benchmark)."""


@cli.group(cls=_LazyGroup, lazy=_LAZY_EXPERIMENT)
def experiment() -> None:
    """Run the paper's experiments."""


@generate.command("stacking")
@click.option("--blocks", "-n", type=int, default=4, show_default=True,
              help="Number of blocks (1-26), named a, b, c, ...")
@click.option("--seed", "-s", type=int, default=0, show_default=True,
              help="Random seed: the same seed gives the same scene.")
@click.option("--encoding", "-e", default="both", show_default=True, help="oc, hybrid or both.")
@click.option("--orientations", default=None,
              help="'all' (the 24 rotations; default for --encoding oc) or 'observer' (the four "
                   "observer orientations; default, and the only choice, for hybrid and both).")
@click.option("--out", "-o", "out_dir", required=True, type=click.Path(file_okay=False),
              help="Output directory.")
@click.option("--force", is_flag=True, help="Replace existing files with other content.")
def generate_stacking(blocks: int, seed: int, encoding: str, orientations: str | None,
                      out_dir: str, force: bool) -> None:
    """Write a random stacking problem (the paper's benchmark) and its scene.

    Blocks stand in random stacks on tablel, tablem and tabler, in random
    orientations; the goal is the tower a-b-...-tabler, aligned.  Writes
    OUT/<enc>/domain.pddl, OUT/<enc>/stacking-b<N>-s<S>.pddl and
    OUT/<enc>/stacking-b<N>-s<S>.scene.json for each encoding.  The scene
    depends only on --blocks, --seed and the orientation set, so oc and hybrid
    files of the same seed describe the same physical scene.
    """
    from ocplan import generate as gen

    for line in gen.stacking_report(gen.generate_stacking(blocks, seed, encoding, out_dir,
                                                          orientations, force)):
        click.echo(line)


# --------------------------------------------------------------------------- solve

@cli.command()
@click.argument("problem", type=click.Path(dir_okay=False))
@click.option("--domain", "-d", type=click.Path(dir_okay=False),
              help="Domain file (default: domain.pddl beside PROBLEM, the IPC per-problem "
                   "names, else the shipped library by the problem's :domain).")
@click.option("--search", "-s", default=None,
              help="astar, wastar, gbfs, lazy_gbfs, lama (lazy GBFS alternating hFF and landmark "
                   "counts), bfs or ucs (default lazy_gbfs; astar with --optimal).")
@click.option("--heuristic", "-H", default=None,
              help="blind, goalcount, goalbound, goalpdb, hmax, hadd, hff, lmcut or lmcount "
                   "(default hff; lmcut with --optimal).")
@click.option("--optimal", is_flag=True,
              help="Prove optimality: A* with symmetry reduction and LM-cut (the goal bound or "
                   "blind first where LM-cut is costly).")
@click.option("--weight", "-w", type=float, default=None,
              help="Weight of h for astar/wastar (weighted A* when > 1; wastar's default is 5).")
@click.option("--time-limit", type=click.FloatRange(min=0), default=None,
              help="Seconds, parsing to post-processing (exit 20 when reached).")
@click.option("--memory-limit", type=click.FloatRange(min=1), default=None,
              help="MiB of peak resident memory, in every stage (exit 21 when reached).")
@click.option("--plan-file", "-o", type=click.Path(dir_okay=False),
              help="Also write the plan to this file (with a header naming its domain and problem).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object instead of text.")
@click.option("--validate", "do_validate", is_flag=True,
              help="Validate the plan found (symbolically).")
@click.option("--physics", is_flag=True, help="With --validate: also replay it in PyBullet.")
@click.option("--raw-plan", is_flag=True,
              help="Keep the plan as the search found it (no post-processing).")
@click.option("--quiet", "-q", is_flag=True, help="No statistics on stderr.")
def solve(**params):
    """Solve PROBLEM and print the plan in IPC format.

    The plan goes to stdout, one (action arg ...) per line, then a cost line;
    statistics go to stderr.
    """
    from ocplan.solve_command import run_solve, usage_problem

    mistake = usage_problem(**params)
    if mistake:
        raise click.UsageError(mistake)
    sys.exit(run_solve(**params))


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
    """The click CLI: user errors print one line and exit with their code
    (the console script is ``ocplan.entry:main``, which comes here for all but
    a plain ``ocplan solve``)."""
    sys.exit(guarded(lambda: _run_click(argv)))


def _run_click(argv: list[str] | None) -> int:
    try:
        cli.main(args=argv, prog_name="ocplan", standalone_mode=False)
    except click.exceptions.Exit as e:
        return e.exit_code
    except click.BadParameter as e:
        line = _path_error(e)
        if line is None:
            e.show()
        else:
            click.echo(line, err=True)
        return exitcodes.INPUT_ERROR
    except click.ClickException as e:
        e.show()
        return exitcodes.INPUT_ERROR
    except click.exceptions.Abort:
        click.echo("aborted", err=True)
        return 130
    return exitcodes.SUCCESS


def _path_error(e: click.BadParameter) -> str | None:
    """One line, ``FILE: error: ...``, for a file argument that click refused
    (a directory given as a file, a file given as a directory), instead of
    click's usage text; None for any other bad parameter."""
    param = e.param
    if param is None or not isinstance(param.type, click.Path):
        return None
    value = None
    tb = e.__traceback__
    while tb is not None:  # the value click.Path.convert was given
        frame = tb.tb_frame
        if frame.f_code.co_name == "convert" and isinstance(frame.f_locals.get("self"), click.Path):
            value = frame.f_locals.get("value")
        tb = tb.tb_next
    if not isinstance(value, (str, os.PathLike)):
        return None
    from ocplan.errors import InputError

    name = param.opts[0] if isinstance(param, click.Option) else param.human_readable_name
    if not param.type.dir_okay and os.path.isdir(value):
        what = f"is a directory, not a file (for {name})"
    elif not param.type.file_okay and os.path.exists(value) and not os.path.isdir(value):
        what = f"is not a directory (for {name})"
    else:
        return None
    return str(InputError(what, source=os.fspath(value)))


if __name__ == "__main__":
    main()
