"""``validate_plan``: the symbolic check, and on request the physics replay, of one plan.

This is the one function ``ocplan validate`` and ``ocplan solve --validate`` call.
numpy and pybullet are imported only when the physics replay is asked for.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

from ocplan.errors import InputError
from ocplan.library import library_domain_file
from ocplan.pddl.ast import Domain, Problem
from ocplan.pddl.plans import PlanFile, read_plan_file
from ocplan.validate.result import INPUT_REASONS, PhysicsResult, ValidationReport
from ocplan.validate.symbolic import SymbolicValidator, _as_step

SCENE_SUFFIXES = (".scene.json", ".json")


def find_scene(problem_file: str | Path | None) -> Path | None:
    """The scene file of a problem: ``pNN.scene.json`` (or ``pNN.json``) beside it."""
    if problem_file is None:
        return None
    p = Path(problem_file)
    for suffix in SCENE_SUFFIXES:
        cand = p.with_name(p.stem + suffix)
        if cand.is_file():
            return cand
    return None


def find_physics_mapping(domain: Domain, domain_file: str | Path | None) -> Path | None:
    """``physics.json`` beside the domain file, else the shipped domains/<name>/physics.json."""
    from ocplan.validate.mapping import FILE_NAME, find_mapping

    found = find_mapping(domain_file)
    if found is not None:
        return found
    shipped = library_domain_file(domain.name)
    if shipped is not None and (shipped.parent / FILE_NAME).is_file():
        return shipped.parent / FILE_NAME
    return None


def _load_domain(domain: Domain | str | Path) -> tuple[Domain, str | None]:
    if isinstance(domain, Domain):
        return domain, None
    from ocplan.pddl import parse_domain_file

    return parse_domain_file(str(domain)), str(domain)


def _load_problem(problem: Problem | str | Path, domain: Domain) -> tuple[Problem, str | None]:
    if isinstance(problem, Problem):
        return problem, None
    from ocplan.pddl import parse_problem_file

    try:
        return parse_problem_file(str(problem), domain), str(problem)
    except TypeError:  # a parser that takes no domain argument
        return parse_problem_file(str(problem)), str(problem)


def validate_plan(
    domain: Domain | str | Path,
    problem: Problem | str | Path,
    plan_steps: Sequence[Any] | PlanFile | str | Path,
    *,
    physics: bool = False,
    scene: Any = None,
    mapping: Any = None,
    domain_file: str | Path | None = None,
    problem_file: str | Path | None = None,
    config: Any = None,
    render_dir: str | Path | None = None,
) -> ValidationReport:
    """Validate a plan symbolically (VAL semantics) and, with ``physics``, by a PyBullet replay.

    ``domain``/``problem`` are ASTs or file paths; ``plan_steps`` is a PlanFile, a
    path, or a sequence of steps (``PlanStep``, ``PlanEntry`` or tuples).
    ``scene`` is an ``ocplan.scene.Scene`` or a scene file path (default: the
    problem's ``.scene.json`` beside it, else the layout from the initial
    state); ``mapping`` a ``PhysicsMapping`` or a physics.json path (default:
    beside the domain file, else the shipped domain of that name); ``config`` a
    ``PhysicsConfig``.  ``render_dir`` (with ``physics``) writes one PNG per step
    and a filmstrip there.  Raises ``OcplanError`` on bad input."""
    dom, dfile = _load_domain(domain)
    prob, pfile = _load_problem(problem, dom)
    domain_file = domain_file or dfile
    problem_file = problem_file or pfile
    plan_source = ""
    declared_cost = None
    if isinstance(plan_steps, (str, Path)):
        plan_steps = read_plan_file(plan_steps)
    if isinstance(plan_steps, PlanFile):
        plan_source = plan_steps.source
        declared_cost = plan_steps.cost
        steps = list(plan_steps.steps)
    else:
        steps = list(plan_steps)

    checker = SymbolicValidator(dom, prob)
    symbolic = checker.validate(steps, declared_cost)
    if prob.domain and prob.domain != dom.name:
        symbolic = _with_warning(symbolic, f"the problem is for domain {prob.domain!r}, the domain is {dom.name!r}")
    phys: PhysicsResult | None = None
    if physics and symbolic.reason not in INPUT_REASONS:
        phys = run_physics(checker, steps, domain_file=domain_file, problem_file=problem_file,
                           scene=scene, mapping=mapping, config=config, render_dir=render_dir)
    return ValidationReport(symbolic, phys, plan_source, str(domain_file or dom.name),
                            str(problem_file or prob.name))


def _with_warning(result, warning: str):
    from dataclasses import replace

    return replace(result, warnings=(*result.warnings, warning))


def run_physics(checker: SymbolicValidator, steps: Sequence[Any], *, domain_file=None, problem_file=None,
                scene=None, mapping=None, config=None, render_dir=None) -> PhysicsResult:
    """The physics replay of ``steps`` on the checker's domain and problem."""
    from ocplan.scene import Scene, load_scene
    from ocplan.validate import physics as phys_mod
    from ocplan.validate.mapping import PhysicsMapping, load_mapping
    from ocplan.validate.world import world_from_facts

    dom = checker.domain
    if not isinstance(mapping, PhysicsMapping):
        path = mapping if mapping is not None else find_physics_mapping(dom, domain_file)
        if path is None:
            raise InputError(
                f"no physics mapping for domain {dom.name!r}: put a physics.json beside the domain file "
                f"(see ocplan/validate/mapping.py for its format)", source=str(domain_file or dom.name))
        mapping = load_mapping(path, dom)
    scene_source = None
    if scene is None:
        found = find_scene(problem_file)
        if found is not None:
            scene, scene_source = load_scene(found), str(found)
    elif not isinstance(scene, Scene):
        scene_source = str(scene)
        scene = load_scene(scene)
    else:
        scene_source = "<scene>"
    facts = sorted(checker.init)
    if scene is not None:
        world = _world_from_scene_checked(scene, mapping, facts, scene_source, checker)
    else:
        world = world_from_facts(mapping, facts, checker.object_type_closure())
    replay_steps = []
    for raw in steps:
        st = _as_step(raw)
        schema = checker.schemas.get(st.action)
        if schema is None or len(schema.params) != len(st.args):
            break  # the symbolic check reports it
        replay_steps.append((st.action, [p.name for p in schema.params], st.args, st.text))
    cfg = config if config is not None else phys_mod.PhysicsConfig()
    result, images = phys_mod.replay_plan(world, mapping, replay_steps, cfg, render=render_dir is not None)
    if render_dir is not None:
        from ocplan.validate.render import write_images

        result = write_images(result, images, render_dir)
    return result


def _world_from_scene_checked(scene, mapping, facts, source, checker):
    """The world of a scene file, after checking it has a body for every object that needs one."""
    from ocplan.validate.world import world_from_scene

    names = {o.name.lower() for o in scene.objects}
    missing = [o for o in sorted(checker.object_types) if o not in names and o not in mapping.abstract_objects
               and _is_body(o, facts, mapping)]
    if missing:
        raise InputError(f"the scene has no object {', '.join(missing)}", source=source)
    return world_from_scene(scene, mapping, facts, source)


def _is_body(obj: str, facts, mapping) -> bool:
    """Does ``obj`` take part in a contact or hold fact (so it must be a body)?"""
    for key in ("face_contacts", "direction_contacts", "in_hand"):
        for pat in mapping.state.get(key, ()):
            for f in facts:
                b = pat.match(f)
                if b and obj in (b.get("base"), b.get("other"), b.get("object")):
                    return True
    return False
