"""``ocplan ground``: the object-centered initial state of a scene, from trained models.

For the oc domain (domains/oc/domain.pddl, conventions in domains/README.md):

* ``(oc F x y)`` for every face F of every block x and for the ``on`` face of
  every table part, y being each object the face models say touches it, or
  ``air`` when none does (``hand`` when the hand grasps x at F);
* ``(in hand x)`` for the object the ``in`` model says the hand holds, else
  ``(in hand air)`` (also when the scene has no hand);
* ``(force x F)`` for the face of x that points up (read off the pose: it is a
  function of one object's orientation, nothing to learn); a held block has none;
* the static ``(isopposite F G)`` facts.

The goal is the paper's tower: blocks in name order a-b-...-tabler, aligned.
Queries the models are not confident about are answered by a teacher when one
is given, else decoded with the symmetry of contacts (``decode_contacts``); they
are listed in the problem's header comment.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

from ocplan.errors import InputError
from ocplan.grounding.features import quaternion_to_matrix
from ocplan.grounding.grounder import Estimate, SymbolGrounder, Teacher, load_models
from ocplan.grounding.predicate import ASK, FALSE, TRUE
from ocplan.grounding.relations import AIR, FACE_AXIS, FACES, HAND, OPPOSITE
from ocplan.scene import Scene, load_scene

TABLE_KIND = "table"


@dataclass
class GroundedState:
    blocks: list[str]
    tables: list[str]
    facts: list[str]
    goal: list[str]
    unsure: list[Estimate] = field(default_factory=list)
    true_atoms: frozenset = frozenset()  # the (predicate, x, y) atoms decided true


def up_face(obj) -> str:
    """The object's own face whose outward normal points most nearly up."""
    R = quaternion_to_matrix(obj.quaternion)
    best, best_z = "on", -2.0
    for face, (axis, sign) in FACE_AXIS.items():
        z = sign * R[2, axis]  # world z of the face's outward normal
        if z > best_z:
            best, best_z = face, z
    return best


def _check_models(grounder: SymbolGrounder, scene: Scene, source: str) -> None:
    missing = [f for f in FACES if f not in grounder.predicates]
    if missing:
        raise InputError(
            f"the models file has no model for the face(s) {', '.join(missing)}; "
            "train models for all six faces with `ocplan train-grounding`",
            source=source,
        )
    for name in FACES:
        if not grounder.predicates[name].is_fitted():
            raise InputError(f"the model of {name!r} is untrained", source=source)
    if scene.get(HAND) is not None and "in" not in grounder.predicates:
        raise InputError("the scene has a hand but the models file has no 'in' model", source=source)


def _name_ok(name: str) -> bool:
    return re.fullmatch(r"[a-z][a-z0-9_-]*", name) is not None


def ground_scene(scene: Scene, grounder: SymbolGrounder, teacher: Teacher | None = None, source: str = "<models>") -> GroundedState:
    """Abstract a scene into oc-domain facts with the grounder's models."""
    _check_models(grounder, scene, source)
    for obj in scene.objects:
        if obj.name == AIR:
            raise InputError("the scene has an object named 'air', which is the abstract 'nothing' object")
        if not _name_ok(obj.name):
            raise InputError(f"object name {obj.name!r} is not a PDDL name (lower-case letters, digits, - and _)")
    if not any(o.kind not in (TABLE_KIND, HAND) and o.name != HAND for o in scene.objects):
        raise InputError("the scene has no block to plan for")
    if scene.get("tabler") is None:
        raise InputError("the goal tower stands on 'tabler', but the scene has no table part of that name")
    if teacher is not None:
        true_atoms, unsure = grounder.abstract_with_unsure(scene, teacher)
    else:
        estimates = grounder.evaluate(scene)
        true_atoms = decode_contacts(estimates)
        unsure = [e for e in estimates if e.decision == ASK]
    state = state_from_atoms(scene, true_atoms)
    state.unsure = unsure
    state.true_atoms = true_atoms
    return state


def decode_contacts(estimates: list[Estimate]) -> frozenset:
    """True atoms from estimates when no teacher can answer the unsure ones.

    Contacts are symmetric and sit on one face: if y touches a face of x, x
    touches a face of y.  So a pair is in contact when a face model of either
    direction is confidently true, or, with no confident answer either way, when
    the best P+ of either direction is at least 0.5.  A pair in contact gets, in
    each direction, its confidently true faces, else the face of highest P+.
    """
    by_pair: dict[tuple[str, str], list[Estimate]] = {}
    atoms = set()
    for e in estimates:
        predicate, x, y = e.atom
        if predicate in FACES:
            by_pair.setdefault((x, y), []).append(e)
        elif e.decision == TRUE or (e.decision == ASK and e.p_true >= 0.5):
            atoms.add(e.atom)
    for (x, y), faces in by_pair.items():
        back = by_pair.get((y, x), [])
        both = faces + back
        confident_true = any(e.decision == TRUE for e in both)
        confident_false = all(e.decision == FALSE for e in both)
        if confident_false:
            continue
        if not confident_true and max(e.p_true for e in both) < 0.5:
            continue
        sure = [e.atom for e in faces if e.decision == TRUE]
        atoms.update(sure or [max(faces, key=lambda e: e.p_true).atom])
    return frozenset(atoms)


def reference_state(scene: Scene, teacher: Teacher) -> GroundedState:
    """The oc facts a teacher (e.g. the geometric oracle) gives for a scene: the ground truth."""
    names = [o.name for o in scene.objects]
    atoms = {(f, x, y) for f in FACES for x in names for y in names if x != y and teacher(scene, f, x, y)}
    if HAND in names:
        atoms |= {("in", HAND, y) for y in names if y != HAND and teacher(scene, "in", HAND, y)}
    return state_from_atoms(scene, frozenset(atoms))


def state_from_atoms(scene: Scene, true_atoms: frozenset) -> GroundedState:
    """oc facts and the tower goal from the true (predicate, x, y) atoms of a scene."""
    tables = sorted(o.name for o in scene.objects if o.kind == TABLE_KIND)
    blocks = sorted(o.name for o in scene.objects if o.kind not in (TABLE_KIND, HAND) and o.name != HAND)
    touching: dict[tuple[str, str], list[str]] = {}
    for predicate, x, y in sorted(true_atoms):
        touching.setdefault((predicate, x), []).append(y)

    held = [y for (p, x), ys in touching.items() if p == "in" and x == HAND for y in ys]
    held = [y for y in held if y in blocks]
    facts = [f"(in hand {h})" for h in held] or ["(in hand air)"]
    facts += [f"(isopposite {f} {OPPOSITE[f]})" for f in FACES]
    for t in tables:
        for y in touching.get(("on", t), []) or [AIR]:
            facts.append(f"(oc on {t} {y})")
        facts.append(f"(force {t} on)")
    for x in blocks:
        for face in FACES:
            for y in touching.get((face, x), []) or [AIR]:
                facts.append(f"(oc {face} {x} {y})")
        if x not in held:
            facts.append(f"(force {x} {up_face(scene.get(x))})")
    below = blocks[1:] + ["tabler"]
    goal = [f"(oc under {x} {y}) (oc on {y} {x})" for x, y in zip(blocks, below)]
    return GroundedState(blocks, tables, facts, goal)


def problem_text(state: GroundedState, name: str, scene_source: str, asked: bool = False) -> str:
    header = [
        f"{HEADER} from {scene_source}.",
        f"; Goal: the tower {'-'.join(state.blocks)}-tabler, aligned.",
    ]
    if state.unsure:
        how = "answered by the teacher" if asked else "decoded from both directions of each contact"
        header.append(f"; {len(state.unsure)} queries were not confident ({how}):")
        header += [
            f";   {e.atom[0]}({e.atom[1]}, {e.atom[2]}) P+={e.p_true:.2f} confidence={e.confidence:.2f} "
            f"n+/(n+ + n-)={e.posterior:.2f}"
            for e in state.unsure
        ]
    objects = [f"    {' '.join(state.blocks)} - block"]
    if state.tables:
        objects.append(f"    {' '.join(state.tables)} - table")
    body = [
        f"(define (problem {name})",
        "  (:domain oc)",
        "  (:objects",
        *objects[:-1],
        objects[-1] + ")",
        "  (:init",
        *(f"    {f}" for f in state.facts[:-1]),
        f"    {state.facts[-1]})",
        "  (:goal (and",
        *(f"    {g}" for g in state.goal[:-1]),
        f"    {state.goal[-1]})))",
    ]
    return "\n".join(header + body) + "\n"


HEADER = "; Object-centered initial state grounded by `ocplan ground`"


def scene_problem_name(scene_path: Path) -> str:
    """The problem name of a scene file: its stem as a PDDL name (``p-`` before a
    stem that does not start with a letter)."""
    stem = re.sub(r"[^a-z0-9_-]", "-", scene_path.name.split(".")[0].lower()) or "grounded"
    return stem if stem[0].isalpha() else "p-" + stem


def written_by_ground(path: Path) -> bool:
    """True when ``path`` starts with the header ``ocplan ground`` writes (so it may be replaced)."""
    try:
        with path.open("r", errors="replace") as fh:
            return fh.read(len(HEADER)) == HEADER
    except OSError:
        return False


@dataclass
class GroundResult:
    out: Path | None
    text: str
    state: GroundedState


def run_ground(
    scene_path: str | Path,
    models_path: str | Path | None = None,
    out: str | Path | None = None,
    name: str | None = None,
    teacher: Teacher | None = None,
    force: bool = False,
) -> GroundResult:
    """Ground a scene file with a models file; write the problem to ``out`` (if given).

    ``models_path`` defaults to the models the oc domain ships.  ``out`` may
    replace an earlier output of ``ocplan ground``; any other existing file
    (above all the inputs) is left alone unless ``force``."""
    if models_path is None:
        from ocplan.library import shipped_grounding_models

        models_path = shipped_grounding_models()
        if models_path is None:
            raise InputError("no models file given and no shipped models found; pass --models")
    scene_path, models_path = Path(scene_path), Path(models_path)
    scene = load_scene(scene_path)
    grounder = load_models(models_path)
    if out is not None:
        out = Path(out)
        for given in (scene_path, models_path):
            if out.exists() and given.exists() and out.resolve() == given.resolve():
                raise InputError("--out is one of the input files; refusing to overwrite it", source=str(out))
        if out.is_dir():
            raise InputError("--out is a directory; give a file name", source=str(out))
        if out.exists() and not force and not written_by_ground(out):
            raise InputError("exists and was not written by `ocplan ground`; not overwritten (use --force)", source=str(out))
    problem_name = name or scene_problem_name(scene_path)
    if not problem_name[0].isalpha():
        problem_name = "p-" + problem_name
    state = ground_scene(scene, grounder, teacher, str(models_path))
    text = problem_text(state, problem_name, scene_path.name, teacher is not None)
    if out is not None:
        try:
            out.write_text(text)
        except OSError as e:
            raise InputError(f"cannot write: {e.strerror}", source=str(out)) from None
    return GroundResult(out, text, state)


__all__ = ["GroundResult", "GroundedState", "ground_scene", "problem_text", "run_ground", "scene_problem_name",
           "up_face", "written_by_ground"]
