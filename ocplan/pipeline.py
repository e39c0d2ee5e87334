"""``plan_scene``: the paper's pipeline in one call (``ocplan plan-scene``).

    scene JSON -> symbol grounding with the learned models -> the oc problem
    -> search -> symbolic validation -> PyBullet replay of the plan from the
    scene itself -> rendered steps

Each stage calls the module that does the work (``ocplan.grounding.ground``,
``ocplan.api.solve``, ``ocplan.validate``) and is timed; the report holds each
stage's outcome and seconds, the grounded problem, the plan, and the queries the
models were unsure about with the answer each one got (asked of the geometric
oracle, or guessed: decoded from both directions of each contact).

>>> from ocplan.pipeline import plan_scene
>>> report = plan_scene("domains/oc/paper-16.scene.json", physics=True)  # doctest: +SKIP
>>> report.ok, len(report.solve.plan), [s.name for s in report.stages]   # doctest: +SKIP
(True, 18, ['ground', 'solve', 'validate', 'physics'])
"""
from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ocplan import exitcodes
from ocplan.errors import InputError, OcplanError, shorten
from ocplan.library import library_domain_file, shipped_grounding_models

PathLike = str | Path


@dataclass
class Stage:
    """One stage of the pipeline: did it succeed, how long it took, what it found."""
    name: str
    ok: bool
    seconds: float
    detail: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        return {"name": self.name, "ok": self.ok, "seconds": round(self.seconds, 6), **self.detail}


@dataclass
class PlanSceneReport:
    """What ``plan_scene`` did.  ``bool(report)`` is True when every stage succeeded."""
    scene_file: str
    models_file: str
    domain_file: str
    problem_name: str
    problem_text: str
    stages: list[Stage]
    unsure: list[dict[str, Any]]
    solve: Any = None        # ocplan.api.SolveResult
    validation: Any = None   # ocplan.validate.ValidationReport (the last check run)
    files: dict[str, str] = field(default_factory=dict)  # what was written: kind -> path

    @property
    def ok(self) -> bool:
        return all(stage.ok for stage in self.stages)

    def __bool__(self) -> bool:
        return self.ok

    @property
    def exit_code(self) -> int:
        """0 when every stage succeeded; else the failing stage's code (the
        search's status code, or 1 for an invalid plan)."""
        if self.solve is None or self.solve.plan is None:
            status = self.solve.status.value if self.solve is not None else "unsolved"
            return exitcodes.STATUS_EXIT[status]
        return exitcodes.SUCCESS if self.ok else exitcodes.PLAN_INVALID

    def to_json(self) -> dict[str, Any]:
        return {
            "ok": self.ok,
            "scene": self.scene_file,
            "models": self.models_file,
            "domain": self.domain_file,
            "problem": self.problem_name,
            "stages": [stage.to_json() for stage in self.stages],
            "unsure": self.unsure,
            "plan": None if self.solve is None or self.solve.plan is None
            else [str(step) for step in self.solve.plan.steps],
            "cost": None if self.solve is None else self.solve.cost,
            "optimal": False if self.solve is None else self.solve.optimal,
            "files": self.files,
            "problem_text": self.problem_text,
        }

    def summary(self) -> str:
        """A few lines for a person: one per stage, then the unsure queries."""
        lines = [f"; scene: {self.scene_file}  models: {self.models_file}  domain: {self.domain_file}"]
        for stage in self.stages:
            facts = ", ".join(f"{k} {v}" for k, v in stage.detail.items()
                              if isinstance(v, (int, float, str)) and k != "message")
            message = stage.detail.get("message")
            lines.append(f"; {stage.name:9} {'ok ' if stage.ok else 'FAILED'} {stage.seconds:7.3f} s"
                         + (f"  {facts}" if facts else "") + (f"  ({message})" if message else ""))
        for query in self.unsure:
            lines.append(f";   unsure {query['atom']}: P+={query['p_true']:.2f}, confidence "
                         f"{query['confidence']:.2f} -> {str(query['answer']).lower()} ({query['how']})")
        for kind, path in self.files.items():
            lines.append(f"; wrote {kind}: {path}")
        return "\n".join(lines) + "\n"


def plan_scene(scene_file: PathLike, models: PathLike | None = None, *, domain: str = "oc",
               goal: str | None = None, optimal: bool = False, time_limit: float | None = None,
               physics: bool = False, render_dir: PathLike | None = None, ask_oracle: bool = False,
               out_dir: PathLike | None = None, name: str | None = None,
               force: bool = False) -> PlanSceneReport:
    """Ground a scene, plan for it, and check the plan; returns the report.

    ``models``: a models file of ``ocplan train-grounding --kind stacking``
    (default: the models ``domains/oc`` ships).  ``domain``: ``"oc"`` (the
    shipped object-centered domain) or the path of a domain over the same
    ``oc``/``force``/``in`` predicates.  ``goal``: a PDDL condition (default:
    the tower of the blocks in name order on ``tabler``, aligned).
    ``time_limit`` bounds the search stage.  ``physics`` replays the plan in
    PyBullet from the scene itself; ``render_dir`` (implies ``physics``) writes
    a PNG per step and a filmstrip there.  ``ask_oracle`` answers the queries
    the models are unsure about with the geometric oracle (PyBullet contacts)
    instead of decoding them.  ``out_dir`` receives NAME.pddl, NAME.plan and
    report.json; files there that are not ours are kept unless ``force``.

    Bad input (a missing file, a scene the oc domain cannot describe, a goal
    that does not parse) raises ``OcplanError`` before anything is written.  A
    search without a plan or an invalid plan is a failed stage in the report."""
    from ocplan.grounding.ground import ground_scene, problem_text, scene_problem_name
    from ocplan.grounding.grounder import load_models
    from ocplan.scene import load_scene

    scene_path = Path(scene_file)
    models_path = Path(models) if models is not None else shipped_grounding_models()
    if models_path is None:
        raise InputError("no models file given and no shipped models found; pass --models "
                         "(a file of `ocplan train-grounding --kind stacking`)")
    domain_path = _domain_file(domain)
    problem_name = name or scene_problem_name(scene_path)
    targets = _output_files(out_dir, problem_name, force) if out_dir is not None else {}
    if render_dir is not None:
        from ocplan.validate.render import prepare_dir

        prepare_dir(render_dir)
        physics = True

    from ocplan.pddl import parse_domain_file, parse_problem

    dom = parse_domain_file(str(domain_path))
    start = time.perf_counter()
    scene = load_scene(scene_path)
    grounder = load_models(models_path)
    teacher = None
    if ask_oracle:
        from ocplan.grounding.oracle import GeometricOracle

        teacher = GeometricOracle()
    state = ground_scene(scene, grounder, teacher, str(models_path))
    if goal is not None:
        state.goal = [goal]
    text = problem_text(state, problem_name, scene_path.name, teacher is not None)
    problem_source = str(targets.get("problem", f"<problem grounded from {scene_path.name}>"))
    try:
        prob = parse_problem(text, problem_source, dom)
    except OcplanError as e:
        if goal is None:
            raise
        raise InputError(f"--goal {shorten(goal, 80)!r} does not fit the grounded problem: "
                         f"{e.message}") from None
    unsure = [_unsure_entry(e, state.true_atoms, teacher is not None) for e in state.unsure]
    stages = [Stage("ground", True, time.perf_counter() - start,
                    {"facts": len(state.facts), "blocks": len(state.blocks), "unsure": len(unsure)})]
    report = PlanSceneReport(str(scene_path), str(models_path), str(domain_path), problem_name, text,
                             stages, unsure)
    if "problem" in targets:
        _write(targets["problem"], text)
        report.files["problem"] = str(targets["problem"])

    from ocplan.api import solve

    start = time.perf_counter()
    result = solve(prob, dom, optimal=optimal, time_limit=time_limit)
    result.domain_file = str(domain_path)
    result.problem_file = report.files.get("problem")
    report.solve = result
    detail: dict[str, Any] = {"status": result.status.value}
    if result.plan is not None:
        detail.update(steps=len(result.plan), cost=result.cost, optimal=result.optimal)
    stages.append(Stage("solve", result.plan is not None, time.perf_counter() - start, detail))
    if result.plan is None:
        return _finish(report, targets)
    if "plan" in targets:
        from ocplan.pddl.plans import write_plan_file

        write_plan_file(targets["plan"], result.plan.steps, result.cost, result.unit_cost,
                        domain_path, targets.get("problem"), overwrite=True)
        report.files["plan"] = str(targets["plan"])

    from ocplan.validate import validate_plan

    steps = list(result.plan.steps)
    start = time.perf_counter()
    symbolic = validate_plan(dom, prob, steps, domain_file=domain_path)
    report.validation = symbolic
    stages.append(Stage("validate", symbolic.valid, time.perf_counter() - start,
                        {} if symbolic.valid else {"message": symbolic.symbolic.message}))
    if physics and symbolic.valid:
        start = time.perf_counter()
        replay = validate_plan(dom, prob, steps, physics=True, scene=scene, domain_file=domain_path,
                               render_dir=render_dir)
        report.validation = replay
        detail = {"max_displacement_m": round(replay.physics.max_displacement_m, 6)}
        if not replay.valid:
            detail["message"] = replay.physics.message
        if render_dir is not None:
            detail["render"] = str(render_dir)
        stages.append(Stage("physics", replay.valid, time.perf_counter() - start, detail))
    return _finish(report, targets)


# --------------------------------------------------------------------------- helpers

def _domain_file(domain: str) -> Path:
    if domain == "oc":
        found = library_domain_file("oc")
        if found is None:
            raise InputError("the shipped oc domain is not installed; pass --domain FILE")
        return found
    path = Path(domain)
    if not path.is_file():
        raise InputError("no such domain file (give 'oc' or the path of a domain over the oc "
                         "predicates)", source=domain)
    return path


def _unsure_entry(estimate, true_atoms: frozenset, asked: bool) -> dict[str, Any]:
    predicate, x, y = estimate.atom
    return {"atom": f"({predicate} {x} {y})", "p_true": round(estimate.p_true, 4),
            "confidence": round(estimate.confidence, 4), "answer": estimate.atom in true_atoms,
            "how": "asked the oracle" if asked else "decoded"}


REPORT_FORMAT = "ocplan-plan-scene"


def _output_files(out_dir: PathLike, name: str, force: bool) -> dict[str, Path]:
    """The files of ``out_dir``; refuses an existing one that ``plan_scene`` did
    not write (unless ``force``) before any stage runs."""
    d = Path(out_dir)
    if d.exists() and not d.is_dir():
        raise InputError("--out needs a folder, this is a file", source=str(d))
    targets = {"problem": d / f"{name}.pddl", "plan": d / f"{name}.plan", "report": d / "report.json"}
    if not force:
        for kind, path in targets.items():
            if path.exists() and not _ours(kind, path):
                raise InputError("exists and was not written by `ocplan plan-scene`; not overwritten "
                                 "(use --force)", source=str(path))
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise InputError(f"cannot create the output folder: {e.strerror}", source=str(d)) from None
    return targets


def _ours(kind: str, path: Path) -> bool:
    """Was ``path`` written by an earlier ``plan_scene`` (a grounded problem, a plan, our report)?"""
    from ocplan.grounding.ground import written_by_ground
    from ocplan.pddl.plans import read_plan_file

    if kind == "problem":
        return written_by_ground(path)
    try:
        if kind == "plan":
            read_plan_file(path)
            return True
        return json.loads(path.read_text()).get("format") == REPORT_FORMAT
    except (OSError, ValueError, OcplanError, AttributeError):
        return False


def _write(path: Path, text: str) -> None:
    try:
        path.write_text(text)
    except OSError as e:
        raise InputError(f"cannot write: {e.strerror}", source=str(path)) from None


def _finish(report: PlanSceneReport, targets: dict[str, Path]) -> PlanSceneReport:
    if "report" in targets:
        report.files["report"] = str(targets["report"])
        _write(targets["report"], json.dumps({"format": REPORT_FORMAT, **report.to_json()}, indent=1) + "\n")
    return report


__all__ = ["PlanSceneReport", "Stage", "plan_scene"]
