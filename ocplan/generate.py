"""The stacking problem generator: the paper's benchmark of blocks on a table.

A scene is a set of stacks over the three table parts tablel, tablem and tabler
(one stack per part), each block with one of the 24 axis-aligned rotations.
The same scene is written as a problem of the object-centered domain
(``domains/oc``), of the combined observer-object domain (``domains/hybrid``)
and as a scene file (``ocplan.scene``) with every object's pose and size.  The
goal is the paper's tower a-b-c-...-tabler, aligned.  Conventions (face axes,
the observer, the orientations) are documented in ``domains/README.md``.

Rotations are exact 3x3 integer matrices (world-from-object, rows), so the
symbolic facts are read off them without floating point.  Pure Python: no
numpy here, so that the generator and the experiment stay light.
"""
from __future__ import annotations

import itertools
import math
import random
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Mapping

from ocplan.errors import InputError
from ocplan.scene import FACE_NORMALS, OPPOSITE_FACE, Scene, SceneObject

Vector = tuple[int, int, int]
Rotation = tuple[Vector, Vector, Vector]  # rows of the world-from-object matrix

BLOCK_NAMES = tuple("abcdefghijklmnopqrstuvwxyz")
TABLE_PARTS = ("tablel", "tablem", "tabler")
ENCODINGS = ("oc", "hybrid")
ENCODING_CHOICES = ("oc", "hybrid", "both")
ORIENTATION_SETS = ("observer", "all")

# The object's own faces: face name -> outward normal in the object's frame.
FACES: dict[str, Vector] = FACE_NORMALS
OPPOSITE = OPPOSITE_FACE
UP: Vector = (0, 0, 1)
DOWN: Vector = (0, 0, -1)

# The hybrid encoding's observer stands at world -y looking towards +y: his
# left and right are world -x and +x (tablel is on his left).
OBSERVER_SIDES: dict[str, Vector] = {"on": (0, 0, 1), "under": (0, 0, -1), "left": (-1, 0, 0), "right": (1, 0, 0)}
HYBRID_FACES = ("on", "under", "left", "right")  # written ocon, ocunder, ocleft, ocright


def _rotation(x_image: Vector, y_image: Vector, z_image: Vector) -> Rotation:
    """The rotation sending the object's x, y, z axes to the given world vectors."""
    cols = (x_image, y_image, z_image)
    return tuple(tuple(cols[c][r] for c in range(3)) for r in range(3))  # type: ignore[return-value]


# The four observer orientations.  Forced by the paper's hybrid plan (its o2o
# facts): an upright block shows its back face (+y) to the observer, so that its
# own left face is on the observer's right, like a person facing the observer.
# The other three turn it about the viewing axis y: upside down, its top to
# the observer's left (horizleft) or right (horizright).
HYBRID_ORIENTATIONS: dict[str, Rotation] = {
    "upright": _rotation((-1, 0, 0), (0, -1, 0), (0, 0, 1)),
    "upsidedown": _rotation((1, 0, 0), (0, -1, 0), (0, 0, -1)),
    "horizleft": _rotation((0, 0, -1), (0, -1, 0), (-1, 0, 0)),
    "horizright": _rotation((0, 0, 1), (0, -1, 0), (1, 0, 0)),
}


def apply(rotation: Rotation, v: Vector) -> Vector:
    return tuple(sum(rotation[r][c] * v[c] for c in range(3)) for r in range(3))  # type: ignore[return-value]


def determinant(m: Rotation) -> int:
    return (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))


def all_rotations() -> tuple[Rotation, ...]:
    """The 24 axis-aligned rotations (signed permutation matrices, det +1), in a fixed order."""
    out = []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1, -1), repeat=3):
            m = tuple(tuple(signs[r] if c == perm[r] else 0 for c in range(3)) for r in range(3))
            if determinant(m) == 1:  # type: ignore[arg-type]
                out.append(m)
    return tuple(out)  # type: ignore[return-value]


def face_towards(rotation: Rotation, direction: Vector) -> str:
    """The object's face whose outward normal points along the world ``direction``."""
    for name, normal in FACES.items():
        if apply(rotation, normal) == direction:
            return name
    raise ValueError(f"no face points along {direction}")  # impossible for an axis-aligned rotation


def hybrid_orientation(rotation: Rotation) -> str | None:
    for name, r in HYBRID_ORIENTATIONS.items():
        if r == rotation:
            return name
    return None


def quaternion(m: Rotation) -> tuple[float, float, float, float]:
    """(x, y, z, w), PyBullet's order, of a rotation matrix (w >= 0)."""
    trace = m[0][0] + m[1][1] + m[2][2]
    if trace > 0:
        s = 2.0 * math.sqrt(trace + 1.0)
        q = ((m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s, 0.25 * s)
    elif m[0][0] >= m[1][1] and m[0][0] >= m[2][2]:
        s = 2.0 * math.sqrt(1.0 + m[0][0] - m[1][1] - m[2][2])
        q = (0.25 * s, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s, (m[2][1] - m[1][2]) / s)
    elif m[1][1] >= m[2][2]:
        s = 2.0 * math.sqrt(1.0 + m[1][1] - m[0][0] - m[2][2])
        q = ((m[0][1] + m[1][0]) / s, 0.25 * s, (m[1][2] + m[2][1]) / s, (m[0][2] - m[2][0]) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + m[2][2] - m[0][0] - m[1][1])
        q = ((m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, 0.25 * s, (m[1][0] - m[0][1]) / s)
    if q[3] < 0:
        q = tuple(-v for v in q)  # type: ignore[assignment]
    return tuple(round(v, 12) + 0.0 for v in q)  # type: ignore[return-value]


# ----------------------------------------------------------------------------- the scene

BLOCK_SIZE = 0.05          # cubes, metres
BLOCK_MASS = 0.1           # kilograms
TABLE_SIZE = (0.30, 0.40, 0.04)
TABLE_GAP = 0.01           # the table parts do not touch each other


@dataclass(frozen=True)
class StackingScene:
    """Stacks over the table parts (bottom block first) and each block's rotation."""

    stacks: tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]]
    rotations: Mapping[str, Rotation]
    meta: Mapping[str, object] = field(default_factory=dict)

    @property
    def blocks(self) -> tuple[str, ...]:
        return tuple(sorted(self.rotations, key=BLOCK_NAMES.index))

    def support(self, block: str) -> str:
        """What ``block`` stands on: a table part or a block."""
        for part, stack in zip(TABLE_PARTS, self.stacks):
            if block in stack:
                i = stack.index(block)
                return part if i == 0 else stack[i - 1]
        raise KeyError(block)

    def above(self, obj: str) -> str | None:
        """The block standing on ``obj`` (a block or a table part), if any."""
        for part, stack in zip(TABLE_PARTS, self.stacks):
            if obj == part:
                return stack[0] if stack else None
            if obj in stack:
                i = stack.index(obj)
                return stack[i + 1] if i + 1 < len(stack) else None
        raise KeyError(obj)


# The initial state of the paper's two 16-step plans (reconstructed from them,
# see domains/README.md): a on tablel, tablem empty, b, c, d on tabler.
PAPER_16 = StackingScene(
    stacks=(("a",), (), ("b", "c", "d")),
    rotations={"a": HYBRID_ORIENTATIONS["horizright"], "b": HYBRID_ORIENTATIONS["horizleft"],
               "c": HYBRID_ORIENTATIONS["horizright"], "d": HYBRID_ORIENTATIONS["horizleft"]},
    meta={"name": "paper-16"},
)


def check_arguments(blocks: int, encoding: str, orientations: str | None) -> str:
    """Validate the generator's arguments; returns the orientation set to use."""
    if not isinstance(blocks, int) or isinstance(blocks, bool) or blocks < 1:
        raise InputError(f"--blocks must be a positive whole number, got {blocks!r}")
    if blocks > len(BLOCK_NAMES):
        raise InputError(f"--blocks {blocks}: at most {len(BLOCK_NAMES)} blocks (named a to z)")
    if encoding not in ENCODING_CHOICES:
        raise InputError(f"unknown encoding {encoding!r} (expected one of {', '.join(ENCODING_CHOICES)})")
    if orientations is None:
        orientations = "all" if encoding == "oc" else "observer"
    if orientations not in ORIENTATION_SETS:
        raise InputError(f"unknown orientation set {orientations!r} (expected one of {', '.join(ORIENTATION_SETS)})")
    if orientations == "all" and encoding != "oc":
        raise InputError("the hybrid encoding knows only the four observer orientations: "
                         "use --orientations observer (the default) with --encoding hybrid or both")
    return orientations


def random_scene(blocks: int, seed: int, orientations: str = "observer") -> StackingScene:
    """A random scene: a function of (blocks, seed, orientations) only."""
    if orientations not in ORIENTATION_SETS:
        raise InputError(f"unknown orientation set {orientations!r}")
    choices = tuple(HYBRID_ORIENTATIONS.values()) if orientations == "observer" else all_rotations()
    rng = random.Random(seed)
    names = list(BLOCK_NAMES[:blocks])
    order = names[:]
    rng.shuffle(order)
    stacks: list[list[str]] = [[], [], []]
    for name in order:
        stacks[rng.randrange(3)].append(name)
    rotations = {name: choices[rng.randrange(len(choices))] for name in names}
    return StackingScene(tuple(tuple(s) for s in stacks), rotations,  # type: ignore[arg-type]
                         {"blocks": blocks, "seed": seed, "orientations": orientations})


def tower(scene: StackingScene) -> list[tuple[str, str]]:
    """The goal tower a-b-...-tabler as (block, what it stands on) pairs."""
    names = scene.blocks
    return [(x, names[i + 1] if i + 1 < len(names) else "tabler") for i, x in enumerate(names)]


# ----------------------------------------------------------------------------- oc problems

def oc_init(scene: StackingScene) -> list[str]:
    facts = ["(in hand air)"]
    facts += [f"(isopposite {f} {OPPOSITE[f]})" for f in FACES]
    for part in TABLE_PARTS:
        facts += [f"(oc on {part} {scene.above(part) or 'air'})", f"(force {part} on)"]
    for x in scene.blocks:
        r = scene.rotations[x]
        down, up = face_towards(r, DOWN), face_towards(r, UP)
        for face in FACES:
            other = scene.support(x) if face == down else (scene.above(x) if face == up else None)
            facts.append(f"(oc {face} {x} {other or 'air'})")
        facts.append(f"(force {x} {up})")
    return facts


def oc_goal(scene: StackingScene) -> list[str]:
    return [f"(oc under {x} {y}) (oc on {y} {x})" for x, y in tower(scene)]


# ----------------------------------------------------------------------------- hybrid problems

def hybrid_o2o() -> list[str]:
    """The static object-to-observer facts, read off the orientations' rotations."""
    return [f"(o2o {side} {name} oc{face_towards(r, direction)})"
            for name, r in HYBRID_ORIENTATIONS.items() for side, direction in OBSERVER_SIDES.items()]


def hybrid_init(scene: StackingScene) -> list[str]:
    facts = ["(emptyhand)"]
    facts += [f"(isopposite {s} {OPPOSITE[s]})" for s in OBSERVER_SIDES]
    facts += hybrid_o2o()
    for part in TABLE_PARTS:
        facts += [f"(isoriented {part} upright)", f"(force {part} on)"]
        if scene.above(part) is None:
            facts += [f"(clear {part} on)", f"(clear {part} ocon)"]
    for x in scene.blocks:
        r = scene.rotations[x]
        orientation = hybrid_orientation(r)
        if orientation is None:
            raise InputError(f"block {x}: its rotation is none of the hybrid encoding's four observer orientations")
        support, top = scene.support(x), scene.above(x)
        facts += [f"(ob under {x} {support})", f"(ob on {support} {x})",
                  f"(isoriented {x} {orientation})", f"(force {x} on)"]
        # Observer sides: nothing touches a block from the left or the right.
        facts += [f"(clear {x} {side})" for side in ("on", "left", "right") if side != "on" or top is None]
        down, up = face_towards(r, DOWN), face_towards(r, UP)
        facts += [f"(clear {x} oc{face})" for face in HYBRID_FACES
                  if face != down and not (face == up and top is not None)]
    return facts


def hybrid_goal(scene: StackingScene) -> list[str]:
    return ([f"(ob under {x} {y}) (ob on {y} {x})" for x, y in tower(scene)]
            + [f"(isoriented {x} upright)" for x in scene.blocks])


# ----------------------------------------------------------------------------- writing

def _describe(scene: StackingScene, encoding: str) -> list[str]:
    lines = []
    for part, stack in zip(TABLE_PARTS, scene.stacks):
        if not stack:
            lines.append(f";   {part}: empty")
            continue
        if encoding == "hybrid":
            desc = [f"{x} ({hybrid_orientation(scene.rotations[x])})" for x in stack]
        else:
            desc = [f"{x} ({face_towards(scene.rotations[x], DOWN)} down)" for x in stack]
        lines.append(f";   {part}: " + " <- ".join(desc))
    return lines


def problem_text(scene: StackingScene, encoding: str, name: str) -> str:
    """The PDDL problem of ``scene`` in ``encoding`` ('oc' or 'hybrid')."""
    init, goal = (oc_init(scene), oc_goal(scene)) if encoding == "oc" else (hybrid_init(scene), hybrid_goal(scene))
    header = [f"; Stacking problem written by `ocplan generate stacking` ({encoding} encoding).",
              f"; Scene: {', '.join(f'{k}={v}' for k, v in scene.meta.items())}",
              *_describe(scene, encoding),
              f"; Goal: the tower {'-'.join(scene.blocks)}-tabler, aligned."]
    body = [
        f"(define (problem {name})",
        f"  (:domain {encoding})",
        "  (:objects",
        f"    {' '.join(scene.blocks)} - block",
        f"    {' '.join(TABLE_PARTS)} - table)",
        "  (:init",
        *(f"    {fact}" for fact in init[:-1]),
        f"    {init[-1]})",
        "  (:goal (and",
        *(f"    {fact}" for fact in goal[:-1]),
        f"    {goal[-1]})))",
    ]
    return "\n".join(header + body) + "\n"


def scene_file_content(scene: StackingScene) -> Scene:
    """The physical scene: table parts (static boxes, tops at z = 0) and cubes."""
    objects = []
    xs = {}
    for i, part in enumerate(TABLE_PARTS):
        x = (i - 1) * (TABLE_SIZE[0] + TABLE_GAP)
        xs[part] = x
        objects.append(SceneObject(part, "table", "box", (round(x, 6), 0.0, -TABLE_SIZE[2] / 2),
                                   (0.0, 0.0, 0.0, 1.0), TABLE_SIZE, True, 0.0))
    for part, stack in zip(TABLE_PARTS, scene.stacks):
        for level, x in enumerate(stack):
            z = round(BLOCK_SIZE * (level + 0.5), 6)
            objects.append(SceneObject(x, "block", "box", (xs[part], 0.0, z), quaternion(scene.rotations[x]),
                                       (BLOCK_SIZE,) * 3, False, BLOCK_MASS))
    objects.sort(key=lambda o: (o.kind != "table", o.name))
    meta = dict(scene.meta)
    meta.update({
        "generator": "ocplan generate stacking",
        "stacks": {part: list(stack) for part, stack in zip(TABLE_PARTS, scene.stacks)},
        "observer": {"position": [0.0, -1.0, 0.3], "looks_towards": "+y",
                     "note": "the hybrid encoding's observer; his right is world +x"},
        "orientations": meta.get("orientations", "observer"),
        "hybrid_orientation": {x: hybrid_orientation(r) for x, r in scene.rotations.items()},
        "down_face": {x: face_towards(r, DOWN) for x, r in scene.rotations.items()},
        "goal_tower": [x for x, _ in tower(scene)] + ["tabler"],
    })
    return Scene(tuple(objects), meta)


@dataclass(frozen=True)
class GeneratedInstance:
    name: str
    scene_files: tuple[Path, ...]
    problem_files: Mapping[str, Path]   # encoding -> problem file
    domain_files: Mapping[str, Path]    # encoding -> domain.pddl copied beside it


def instance_name(blocks: int, seed: int) -> str:
    return f"stacking-b{blocks}-s{seed}"


def _shipped_domain(encoding: str) -> Path:
    from ocplan.library import shipped_domains_dir

    library = shipped_domains_dir()
    path = library / encoding / "domain.pddl" if library is not None else None
    if path is None or not path.is_file():
        raise InputError(f"the shipped {encoding} domain (domains/{encoding}/domain.pddl) is not installed")
    return path


def generate_stacking(blocks: int, seed: int, encoding: str, out_dir: str | Path,
                      orientations: str | None = None, force: bool = False) -> GeneratedInstance:
    """Write one random stacking instance into ``out_dir``.

    Layout: ``OUT/<enc>/domain.pddl``, ``OUT/<enc>/<name>.pddl`` and beside each
    problem its scene ``OUT/<enc>/<name>.scene.json`` (the same bytes for every
    encoding), ``<name>`` = ``stacking-b<N>-s<S>``.  An existing file with other
    content is never replaced unless ``force``: an InputError names it.
    """
    orientations = check_arguments(blocks, encoding, orientations)
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise InputError(f"--seed must be a whole number, got {seed!r}")
    scene = random_scene(blocks, seed, orientations)
    name = instance_name(blocks, seed)
    encodings = ENCODINGS if encoding == "both" else (encoding,)
    return write_instance(scene, name, encodings, Path(out_dir), force)


def write_instance(scene: StackingScene, name: str, encodings: Iterable[str], out: Path,
                   force: bool = False) -> GeneratedInstance:
    import json

    scene_text = json.dumps(scene_file_content(scene).to_json(), indent=1) + "\n"
    planned: list[tuple[Path, str]] = []
    problems, domains, scenes = {}, {}, []
    for enc in encodings:
        folder = out / enc
        domain_text = _shipped_domain(enc).read_text()
        problems[enc], domains[enc] = folder / f"{name}.pddl", folder / "domain.pddl"
        scenes.append(folder / f"{name}.scene.json")
        planned += [(domains[enc], domain_text), (problems[enc], problem_text(scene, enc, name)),
                    (scenes[-1], scene_text)]
    if out.exists() and not out.is_dir():
        raise InputError("--out must be a directory, but a file of that name exists", source=str(out))
    # Refuse before writing anything, so a refused run leaves the folder untouched.
    for path, text in planned:
        if path.is_dir():
            raise InputError("a directory is in the way of an output file", source=str(path))
        if path.exists() and not force and path.read_text() != text:
            raise InputError("exists with other content; not overwritten (use --force to replace it)",
                             source=str(path))
    try:
        for path, text in planned:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
    except OSError as e:
        raise InputError(f"cannot write: {e.strerror}", source=str(e.filename or out)) from None
    return GeneratedInstance(name, tuple(scenes), problems, domains)


def stacking_report(result: GeneratedInstance) -> list[str]:
    """The lines ``ocplan generate stacking`` prints: each problem file, then the scene."""
    return [f"{enc}: {path}" for enc, path in result.problem_files.items()] + \
        [f"scene: {result.scene_files[0]}"]
