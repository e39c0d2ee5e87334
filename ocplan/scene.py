"""The scene file: each object's pose and bounding-box size, as JSON.

Written by ``ocplan generate`` and by the grounding scenes, read by the physics
replay (``ocplan validate --physics``) and by ``ocplan ground``.  Format::

    {"format": "ocplan-scene", "version": 1,
     "objects": [{"name": "a", "kind": "block", "shape": "box",
                  "position": [x, y, z], "quaternion": [qx, qy, qz, qw],
                  "size": [sx, sy, sz], "static": false, "mass": 0.1}, ...],
     "meta": {...}}

Units are metres and kilograms; the quaternion is in PyBullet's (x, y, z, w)
order; ``size`` is the full extent of the bounding box along the object's own
x, y and z axes (for a cylinder sx = sy = diameter, sz = height, axis = local z).
The world z axis points up; the table top is at z = 0.
"""
from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from ocplan.errors import InputError
from ocplan.files import read_json

FORMAT = "ocplan-scene"
SHAPES = ("box", "cylinder")

# The object-centered face names (the team convention of domains/README.md,
# shared by the generator, the symbol grounding and the physics replay): face
# -> outward normal in the object's own frame.
FACE_NORMALS: dict[str, tuple[int, int, int]] = {
    "on": (0, 0, 1), "under": (0, 0, -1),
    "right": (1, 0, 0), "left": (-1, 0, 0),
    "back": (0, 1, 0), "front": (0, -1, 0),
}
OPPOSITE_FACE = {"on": "under", "under": "on", "right": "left", "left": "right",
                 "back": "front", "front": "back"}


@dataclass(frozen=True)
class SceneObject:
    name: str
    kind: str
    shape: str
    position: tuple[float, float, float]
    quaternion: tuple[float, float, float, float]
    size: tuple[float, float, float]
    static: bool = False
    mass: float = 0.1


@dataclass(frozen=True)
class Scene:
    objects: tuple[SceneObject, ...]
    meta: dict[str, Any] = field(default_factory=dict)

    def get(self, name: str) -> SceneObject | None:
        for o in self.objects:
            if o.name == name:
                return o
        return None

    def to_json(self) -> dict[str, Any]:
        return {
            "format": FORMAT,
            "version": 1,
            "objects": [
                {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(o).items()}
                for o in self.objects
            ],
            "meta": self.meta,
        }


def save_scene(scene: Scene, path: str | Path) -> None:
    Path(path).write_text(json.dumps(scene.to_json(), indent=1) + "\n")


def _vector(src: str, obj: str, key: str, value: Any, n: int) -> tuple[float, ...]:
    if (
        not isinstance(value, (list, tuple))
        or len(value) != n
        or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in value)
    ):
        raise InputError(f"object {obj!r}: field {key!r} must be a list of {n} finite numbers", source=src)
    return tuple(float(v) for v in value)


def scene_from_json(data: Any, source: str = "<scene>") -> Scene:
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise InputError(f"not an ocplan scene (expected \"format\": \"{FORMAT}\")", source=source)
    objs = data.get("objects")
    if not isinstance(objs, list):
        raise InputError("field 'objects' must be a list", source=source)
    out = []
    seen = set()
    for i, o in enumerate(objs):
        if not isinstance(o, dict):
            raise InputError(f"objects[{i}] must be an object", source=source)
        for key in ("name", "position", "quaternion", "size"):
            if key not in o:
                raise InputError(f"objects[{i}] has no field {key!r}", source=source)
        name = o["name"]
        if not isinstance(name, str) or not name:
            raise InputError(f"objects[{i}]: 'name' must be a non-empty string", source=source)
        if name in seen:
            raise InputError(f"object {name!r} appears twice", source=source)
        seen.add(name)
        shape = o.get("shape", "box")
        if shape not in SHAPES:
            raise InputError(f"object {name!r}: unknown shape {shape!r} (expected one of {', '.join(SHAPES)})", source=source)
        quaternion = _vector(source, name, "quaternion", o["quaternion"], 4)
        if sum(v * v for v in quaternion) < 1e-12:
            raise InputError(f"object {name!r}: the quaternion is zero, not a rotation", source=source)
        size = _vector(source, name, "size", o["size"], 3)
        if min(size) <= 0:
            raise InputError(f"object {name!r}: sizes must be positive", source=source)
        out.append(
            SceneObject(
                name=name,
                kind=str(o.get("kind", "block")),
                shape=shape,
                position=_vector(source, name, "position", o["position"], 3),
                quaternion=quaternion,
                size=size,
                static=bool(o.get("static", False)),
                mass=float(o.get("mass", 0.1)),
            )
        )
    meta = data.get("meta", {})
    return Scene(tuple(out), meta if isinstance(meta, dict) else {})


def load_scene(path: str | Path) -> Scene:
    return scene_from_json(read_json(path, "scene"), str(path))
