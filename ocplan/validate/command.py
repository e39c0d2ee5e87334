"""``ocplan validate PLAN [--domain D] [--problem P] [--physics] [--json] [--render DIR]``
(plus ``--scene FILE``, ``--mapping FILE``, ``--physics-param NAME=VALUE``).

Exit codes: 0 every requested check passed; 1 the plan is invalid; 2 input
error (missing or unreadable file, parse error, a plan step naming an unknown
action or object, or with the wrong number of arguments); 3 unsupported PDDL.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import click

from ocplan import exitcodes
from ocplan.errors import InputError, OcplanError


def find_problem_file(plan_file: str | Path) -> Path:
    """The problem with the plan's stem beside it: p01.plan -> p01.pddl."""
    plan = Path(plan_file)
    stems = [plan.stem]
    if plan.stem.endswith(".pddl"):      # p01.pddl.plan
        stems.append(plan.stem[:-5])
    if plan.suffix and plan.suffix[1:].isdigit():   # sas_plan.1 style: p01.plan.1
        stems.append(Path(plan.stem).stem)
    for stem in stems:
        cand = plan.with_name(stem + ".pddl")
        if cand.is_file() and cand.resolve() != plan.resolve():
            return cand
    raise InputError(
        f"no problem file found: the plan has no '; problem: PATH' header and there is no "
        f"{stems[0]}.pddl beside it; pass --problem", source=str(plan))


def resolve_inputs(plan_file: str, domain: str | None, problem: str | None):
    """Read the plan and decide its domain and problem files (header, then lookup)."""
    from ocplan.pddl.plans import read_plan_file

    plan = read_plan_file(plan_file)
    problem_file = problem or plan.problem_file
    if problem_file is None:
        problem_file = str(find_problem_file(plan_file))
    domain_file = domain or plan.domain_file
    if domain_file is None:
        from ocplan.api import find_domain_file

        domain_file = str(find_domain_file(problem_file))
    for kind, f in (("domain", domain_file), ("problem", problem_file)):
        if not Path(f).is_file():
            where = "named in the plan's header" if (kind == "domain" and not domain) or \
                (kind == "problem" and not problem) else "given"
            raise InputError(f"{kind} file not found ({where})", source=str(f))
    return plan, domain_file, problem_file


def physics_config(params: tuple[str, ...] = ()):
    """A PhysicsConfig with ``NAME=VALUE`` overrides (e.g. ``max_displacement_m=0.01``)."""
    import dataclasses

    from ocplan.validate.physics import PhysicsConfig

    fields = {f.name: f for f in dataclasses.fields(PhysicsConfig)}
    values = {}
    for item in params:
        name, sep, raw = item.partition("=")
        name = name.strip().replace("-", "_")
        if not sep or name not in fields:
            raise InputError(f"--physics-param {item!r}: expected NAME=VALUE with NAME one of "
                             f"{', '.join(fields)}")
        kind = int if name in ("solver_iterations", "substeps") else float
        try:
            values[name] = kind(raw)
        except ValueError:
            raise InputError(f"--physics-param {item!r}: {raw!r} is not a number") from None
        if values[name] < 0:
            raise InputError(f"--physics-param {item!r}: must not be negative")
    return PhysicsConfig(**values)


def run_validate(plan_file: str, domain: str | None = None, problem: str | None = None, *,
                 physics: bool = False, render: str | None = None, scene: str | None = None,
                 mapping: str | None = None, physics_params: tuple[str, ...] = ()):
    """Everything ``ocplan validate`` does but printing: returns the ValidationReport."""
    from ocplan.validate.validator import validate_plan

    plan, domain_file, problem_file = resolve_inputs(plan_file, domain, problem)
    if render is not None:
        from ocplan.validate.render import prepare_dir

        prepare_dir(render)
        physics = True
    if physics_params:
        physics = True
    config = physics_config(physics_params) if physics else None
    return validate_plan(domain_file, problem_file, plan, physics=physics, scene=scene, mapping=mapping,
                         config=config, render_dir=render)


@click.command("validate")
@click.argument("plan", type=click.Path(dir_okay=False))
@click.option("--domain", "-d", type=click.Path(dir_okay=False),
              help="Domain file (default: from the plan's '; domain:' header, else domain.pddl "
                   "beside the problem, the IPC per-problem names, or the shipped library).")
@click.option("--problem", "-p", type=click.Path(dir_okay=False),
              help="Problem file (default: from the plan's '; problem:' header, else the "
                   "problem with the plan's stem beside it).")
@click.option("--physics", is_flag=True,
              help="Also replay the plan in PyBullet and check geometric and force consistency.")
@click.option("--scene", type=click.Path(dir_okay=False),
              help="With --physics: the scene JSON to start from (default: PROBLEM.scene.json "
                   "beside the problem, else a layout from the initial state).")
@click.option("--mapping", type=click.Path(dir_okay=False),
              help="With --physics: the physics.json of the domain (default: beside the domain).")
@click.option("--physics-param", "physics_params", multiple=True, metavar="NAME=VALUE",
              help="Change a threshold or engine setting of the replay (implies --physics), e.g. "
                   "max_displacement_m=0.01, max_rotation_rad, max_speed_mps, penetration_m, "
                   "hold_s, settle_s, friction; see ocplan.validate.physics.PhysicsConfig.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object instead of the report.")
@click.option("--render", type=click.Path(file_okay=False),
              help="Write a PNG per step and filmstrip.png of the replay to this folder "
                   "(implies --physics).")
def validate_command(plan, domain, problem, physics, scene, mapping, physics_params, as_json, render):
    """Validate PLAN symbolically (VAL semantics) and, with --physics, in PyBullet.

    Exit status: 0 valid, 1 invalid, 2 input error (missing file, parse error,
    unknown action or object, wrong arity), 3 unsupported PDDL feature.
    """
    try:
        report = run_validate(plan, domain, problem, physics=physics, render=render, scene=scene,
                              mapping=mapping, physics_params=physics_params)
    except OcplanError as e:
        if as_json:
            click.echo(json.dumps({"valid": False, "error": str(e), "symbolic": None, "physics": None}))
        click.echo(str(e), err=True)
        sys.exit(e.exit_code)
    code = report.exit_code
    if as_json:
        click.echo(json.dumps(report.to_json()))
    else:
        click.echo(report.text(), nl=False)
    if code == exitcodes.INPUT_ERROR:
        click.echo(f"{plan}:{report.symbolic.line or 1}: error: {report.symbolic.message}", err=True)
    sys.exit(code)
