"""The nominal physical world of a replay: bodies, their ideal poses, what the hand holds.

Built from a scene file (``ocplan.scene``) when there is one, else from the
problem's initial facts read through the domain's physics mapping: static
bodies first, then every object placed against the face of an already placed
one that it touches (breadth first, names sorted, so the layout is
deterministic).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable

import numpy as np

from ocplan.errors import InputError
from ocplan.scene import Scene
from ocplan.validate.mapping import PhysicsMapping
from ocplan.validate.poses import (
    Body, Pose, axis_vec, matrix_from_quaternion, nearest_axis, pose_against,
    rotation_from_pairs, rotation_with_down,
)

STATIC_DEFAULT_SIZE = (0.2, 0.2, 0.04)
STATIC_SPACING = 0.25
PALETTE = [
    (0.85, 0.25, 0.2, 1), (0.2, 0.5, 0.85, 1), (0.25, 0.7, 0.3, 1), (0.95, 0.75, 0.15, 1),
    (0.6, 0.35, 0.75, 1), (0.95, 0.5, 0.1, 1), (0.3, 0.75, 0.75, 1), (0.8, 0.4, 0.6, 1),
]
STATIC_COLOR = (0.55, 0.45, 0.35, 1)


@dataclass
class World:
    bodies: dict[str, Body]
    poses: dict[str, Pose]                 # bodies not held
    held: tuple[str, str] | None = None    # (object, grasped face name)
    source: str = ""
    orientation_tables: dict[str, np.ndarray] = field(default_factory=dict)

    def copy(self) -> "World":
        return World(dict(self.bodies), {k: v.copy() for k, v in self.poses.items()},
                     self.held, self.source, self.orientation_tables)


def orientation_tables(mapping: PhysicsMapping, facts: Iterable[tuple[str, ...]]) -> dict[str, np.ndarray]:
    """Orientation name -> rotation, from "orientations" and from the "orientation_facts" pattern."""
    pairs: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
    for name, table in mapping.orientations.items():
        for axis, face in table.items():
            pairs.setdefault(name, []).append((axis_vec(mapping.face_axis(face)), axis_vec(axis)))
    if mapping.orientation_facts is not None:
        for fact in sorted(facts):
            b = mapping.orientation_facts.match(fact)
            if b is None or b["face"] not in mapping.faces:
                continue
            try:
                world_axis = mapping.direction_axis(b["direction"])
            except InputError:
                continue
            pairs.setdefault(b["orientation"], []).append(
                (axis_vec(mapping.face_axis(b["face"])), axis_vec(world_axis)))
    out = {}
    for name, ps in pairs.items():
        # de-duplicate, keep order
        uniq = []
        for loc, wld in ps:
            if not any(np.array_equal(loc, l2) and np.array_equal(wld, w2) for l2, w2 in uniq):
                uniq.append((loc, wld))
        out[name] = rotation_from_pairs(uniq, f"orientation {name!r} ({mapping.source})")
    return out


def _body_for(mapping: PhysicsMapping, name: str, index: int, static: bool) -> Body:
    spec = mapping.static_bodies.get(name) if static else None
    if spec is None and static:
        spec = {"size": STATIC_DEFAULT_SIZE}
    if spec is None:
        spec = mapping.default_body
    return Body(
        name=name, shape=str(spec.get("shape", "box")), size=tuple(float(x) for x in spec["size"]),
        mass=float(spec.get("mass", 0.1)), static=static,
        color=STATIC_COLOR if static else PALETTE[index % len(PALETTE)],
    )


def world_from_scene(scene: Scene, mapping: PhysicsMapping, facts: Iterable[tuple[str, ...]],
                     source: str) -> World:
    facts = list(facts)
    bodies, poses = {}, {}
    movable = sorted(o.name.lower() for o in scene.objects if not o.static)
    for o in scene.objects:
        name = o.name.lower()
        color = STATIC_COLOR if o.static else PALETTE[movable.index(name) % len(PALETTE)]
        bodies[name] = Body(name, o.shape, tuple(o.size), o.mass, o.static, color)
        poses[name] = Pose(np.array(o.position, dtype=float), matrix_from_quaternion(o.quaternion))
    held = _held(mapping, facts)
    if held is not None:
        poses.pop(held[0], None)
        if held[0] not in bodies:
            bodies[held[0]] = _body_for(mapping, held[0], len(movable), False)
    return World(bodies, poses, held, f"scene file {source}", orientation_tables(mapping, facts))


def _held(mapping: PhysicsMapping, facts: list[tuple[str, ...]]) -> tuple[str, str] | None:
    for pat in mapping.state.get("in_hand", ()):
        for fact in sorted(facts):
            b = pat.match(fact)
            if b is not None and b["object"] not in mapping.abstract_objects:
                return b["object"], b["face"]
    return None


def world_from_facts(mapping: PhysicsMapping, facts: Iterable[tuple[str, ...]],
                     object_types: dict[str, Iterable[str]] | None = None) -> World:
    """Lay the initial state out: a pose for every object from which face touches what.

    ``object_types`` maps each object to its types and their ancestors (for the
    mapping's "static_types")."""
    facts = sorted(set(facts))
    object_types = object_types or {}
    tables = orientation_tables(mapping, facts)
    held = _held(mapping, facts)
    held_name = held[0] if held else None
    contacts = _contacts(mapping, facts)
    static_names = _static_names(mapping, facts, object_types)
    names = _names_to_lay_out(contacts, static_names, held_name, facts, object_types)
    bodies, poses = _bodies_and_static_poses(mapping, names, contacts, static_names, held_name)
    rotation_of = _RotationRule(mapping, contacts, _oriented_objects(mapping, facts, tables),
                                _up_faces(mapping, facts), tables)
    _place_by_contacts(contacts, bodies, poses, held_name, rotation_of)
    _check_all_placed(mapping, names, poses, held_name)
    _check_side_by_side(bodies, poses)
    return World(bodies, poses, held, "symbolic initial state", tables)


# (base, other) -> ("face", base face axis) or ("dir", world axis)
Contacts = dict[tuple[str, str], tuple[str, str]]


def _contacts(mapping: PhysicsMapping, facts: list[tuple[str, ...]]) -> Contacts:
    """Which object touches which, from the "face_contacts" then the "direction_contacts" patterns."""
    abstract = mapping.abstract_objects
    contacts: Contacts = {}
    for pat in mapping.state.get("face_contacts", ()):
        for fact in facts:
            b = pat.match(fact)
            if b is None or b["base"] in abstract or b["other"] in abstract:
                continue
            if b["face"] not in mapping.faces:
                continue
            contacts.setdefault((b["base"], b["other"]), ("face", mapping.face_axis(b["face"])))
    for pat in mapping.state.get("direction_contacts", ()):
        for fact in facts:
            b = pat.match(fact)
            if b is None or b["base"] in abstract or b["other"] in abstract:
                continue
            try:
                axis = mapping.direction_axis(b["direction"])
            except InputError:
                continue
            contacts.setdefault((b["base"], b["other"]), ("dir", axis))
    return contacts


def _oriented_objects(mapping: PhysicsMapping, facts: list[tuple[str, ...]],
                      tables: dict[str, np.ndarray]) -> dict[str, str]:
    """Object -> the name of its orientation, where a fact states a known one."""
    orientation: dict[str, str] = {}
    for pat in mapping.state.get("orientation", ()):
        for fact in facts:
            b = pat.match(fact)
            if b is not None and b["orientation"] in tables:
                orientation.setdefault(b["object"], b["orientation"])
    return orientation


def _up_faces(mapping: PhysicsMapping, facts: list[tuple[str, ...]]) -> dict[str, str]:
    """Object -> the face that looks up, where a fact says so."""
    up_face: dict[str, str] = {}
    for pat in mapping.state.get("up_face", ()):
        for fact in facts:
            b = pat.match(fact)
            if b is not None and b["face"] in mapping.faces:
                up_face.setdefault(b["object"], b["face"])
    return up_face


def _static_names(mapping: PhysicsMapping, facts: list[tuple[str, ...]],
                  object_types: dict[str, Iterable[str]]) -> set[str]:
    """Objects declared static: by name, by type ("static_types") or by a "static" fact."""
    static_names = set(mapping.static_bodies)
    for obj, types in object_types.items():
        if mapping.static_types & set(types):
            static_names.add(obj)
    for pat in mapping.state.get("static", ()):
        for fact in facts:
            b = pat.match(fact)
            if b is not None:
                static_names.add(b["object"])
    return static_names


def _names_to_lay_out(contacts: Contacts, static_names: set[str], held_name: str | None,
                      facts: list[tuple[str, ...]], object_types: dict[str, Iterable[str]]) -> list[str]:
    """Every object in a contact, the held one, and the static ones the problem mentions."""
    mentioned_static = {n for n in static_names
                        if n in object_types or any(n in f[1:] for f in facts)}
    return sorted({n for pair in contacts for n in pair} | ({held_name} if held_name is not None else set())
                  | mentioned_static)


def _bodies_and_static_poses(mapping: PhysicsMapping, names: list[str], contacts: Contacts,
                             static_names: set[str], held_name: str | None,
                             ) -> tuple[dict[str, Body], dict[str, Pose]]:
    """A body for every name; a pose for the static ones (declared, else in a row along x)."""
    others = {o for (_, o) in contacts}
    bodies: dict[str, Body] = {}
    poses: dict[str, Pose] = {}
    movable_index = 0
    auto_static = 0
    for name in names:
        # declared static, or never resting against anything: a table part, a tray
        static = name in static_names or (name not in others and name != held_name)
        body = _body_for(mapping, name, movable_index, static)
        if not static:
            movable_index += 1
        bodies[name] = body
        if static:
            spec = mapping.static_bodies.get(name)
            if spec is not None:
                R = matrix_from_quaternion(spec["quaternion"]) if "quaternion" in spec else np.eye(3)
                poses[name] = Pose(np.array(spec["position"], dtype=float), R)
            else:
                x = auto_static * STATIC_SPACING
                auto_static += 1
                poses[name] = Pose(np.array([x, 0.0, -body.size[2] / 2]), np.eye(3))
    return bodies, poses


@dataclass
class _RotationRule:
    """The rotation of an object laid against another, from what the facts say of it."""
    mapping: PhysicsMapping
    contacts: Contacts
    orientation: dict[str, str]
    up_face: dict[str, str]
    tables: dict[str, np.ndarray]

    def __call__(self, base: str, other: str, n: np.ndarray) -> np.ndarray:
        """Rotation of ``other`` touching ``base``; n is the contact normal, pointing at other."""
        if other in self.orientation:
            return self.tables[self.orientation[other]]
        rev = self.contacts.get((other, base))
        if rev is not None and rev[0] == "face":
            local_down = axis_vec(rev[1])            # this face of other looks at base
        elif other in self.up_face and n[2] > 0.5:
            local_down = -axis_vec(self.mapping.face_axis(self.up_face[other]))
        else:
            local_down = -n                          # keep its axes along the world's
        return rotation_with_down(local_down, -n)


def _place_by_contacts(contacts: Contacts, bodies: dict[str, Body], poses: dict[str, Pose],
                       held_name: str | None, rotation_of: _RotationRule) -> None:
    """Place supports first (contacts along +z), then side contacts, each against a placed base."""
    for vertical_only in (True, False):
        progress = True
        while progress:
            progress = False
            for (base, other), (kind, axis) in sorted(contacts.items()):
                if base not in poses or other in poses or other == held_name:
                    continue
                if base not in bodies or other not in bodies:
                    continue
                base_pose = poses[base]
                base_axis, n = _contact_normal(base_pose, kind, axis)
                if vertical_only and n[2] < 0.5:
                    continue
                R = rotation_of(base, other, n)
                poses[other] = pose_against(bodies[base], base_pose, base_axis, bodies[other], R)
                progress = True


def _contact_normal(base_pose: Pose, kind: str, axis: str) -> tuple[np.ndarray, np.ndarray]:
    """(the base's local contact axis, the world normal at the contact, pointing away from base)."""
    if kind == "face":
        base_axis = axis_vec(axis)
        return base_axis, base_pose.rotation @ base_axis
    n = axis_vec(axis)
    name_axis, _ = nearest_axis(base_pose.rotation.T @ n)
    return axis_vec(name_axis), n


def _check_all_placed(mapping: PhysicsMapping, names: list[str], poses: dict[str, Pose],
                      held_name: str | None) -> None:
    lost = [n for n in names if n not in poses and n != held_name]
    if lost:
        raise InputError(
            f"cannot work out where {', '.join(lost)} is from the initial state: no contact with a "
            f"placed object (give a scene file, or declare the facts in {mapping.source})")


def _check_side_by_side(bodies: dict[str, Body], poses: dict[str, Pose]) -> None:
    """Two objects centred on the same face would overlap: spread them along x."""
    groups: dict[tuple, list[str]] = {}
    for name, pose in poses.items():
        if bodies[name].static:
            continue
        key = tuple(np.round(pose.position, 6))
        groups.setdefault(key, []).append(name)
    for key, members in groups.items():
        if len(members) < 2:
            continue
        members.sort()
        widths = [float((np.abs(poses[m].rotation) @ bodies[m].half)[0]) * 2 for m in members]
        total = sum(widths) + 0.01 * (len(members) - 1)
        x = -total / 2
        for m, w in zip(members, widths):
            poses[m].position[0] += x + w / 2
            x += w + 0.01
