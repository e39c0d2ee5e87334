"""``ocplan plan-scene``: options in, ``ocplan.pipeline.plan_scene`` called, the report out."""
from __future__ import annotations

import json
import sys

import click

from ocplan.solve_command import guarded


@click.command("plan-scene")
@click.argument("scene_file", type=click.Path(dir_okay=False))
@click.option("--models", "models_file", type=click.Path(dir_okay=False), default=None,
              help="Models file of `ocplan train-grounding --kind stacking` (default: the models "
                   "shipped with the oc domain).")
@click.option("--domain", default="oc", show_default=True,
              help="'oc' (the shipped object-centered domain) or a domain file over the oc predicates.")
@click.option("--goal", default=None,
              help="The goal as a PDDL condition, e.g. '(and (oc under b a) (oc on a b))' "
                   "(default: the tower of the blocks in name order on tabler).")
@click.option("--optimal", is_flag=True, help="Prove the plan optimal (ocplan solve --optimal).")
@click.option("--time-limit", type=click.FloatRange(min=0, min_open=True), default=None,
              help="Seconds for the search stage.")
@click.option("--physics", is_flag=True, help="Replay the plan in PyBullet from the scene and check it.")
@click.option("--render", "render_dir", type=click.Path(file_okay=False), default=None,
              help="Write a PNG per step and filmstrip.png of the replay to this folder (implies --physics).")
@click.option("--ask-oracle", is_flag=True,
              help="Ask the geometric oracle (PyBullet contacts) the queries the models are unsure "
                   "about, instead of decoding them from both directions of each contact.")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help="Folder for NAME.pddl (the grounded problem), NAME.plan and report.json.")
@click.option("--name", default=None, help="Problem name (default: from the scene file name).")
@click.option("--json", "as_json", is_flag=True, help="Print the report as one JSON object.")
@click.option("--force", is_flag=True, help="Replace files in --out that plan-scene did not write.")
def plan_scene_command(scene_file, models_file, domain, goal, optimal, time_limit, physics, render_dir,
                       ask_oracle, out_dir, name, as_json, force) -> None:
    """Scene to checked plan: ground SCENE_FILE with the learned models, write
    the oc problem, solve it, validate the plan symbolically and (--physics) in
    PyBullet, and render it.

    Prints the plan (IPC format) on stdout and one line per stage on stderr, or
    with --json the report (each stage's result and seconds, the queries the
    models were unsure about and the answer each got).  Exit status: 0 every
    stage succeeded, 1 the plan is invalid, 2 input error, 10/11/20/21 no plan
    (as `ocplan solve`).
    """
    def run() -> int:
        from ocplan.pipeline import plan_scene

        report = plan_scene(scene_file, models_file, domain=domain, goal=goal, optimal=optimal,
                            time_limit=time_limit, physics=physics, render_dir=render_dir,
                            ask_oracle=ask_oracle, out_dir=out_dir, name=name, force=force)
        if as_json:
            sys.stdout.write(json.dumps(report.to_json()) + "\n")
        else:
            if report.solve is not None and report.solve.plan is not None:
                from ocplan.pddl.plans import format_plan

                result = report.solve
                sys.stdout.write(format_plan(result.plan.steps, result.cost, result.unit_cost))
            sys.stderr.write(report.summary())
        sys.stdout.flush()
        return report.exit_code

    sys.exit(guarded(run))
