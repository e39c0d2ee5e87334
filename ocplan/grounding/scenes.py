"""Random manipulation scenes simulated in PyBullet (DIRECT mode), settled under gravity.

Two generators:

* ``paper_scene``: the paper's grounding scenarios: a cup (small cylinder), a
  bottle (large cylinder), a block, a hand (a palm with two fingers) and the
  table split into tablel, tablem and tabler.  Each object is put on the table,
  on another object or in the hand, upright or not, with any yaw.
* ``stacking_scene``: blocks a, b, c, d in stacks on the table parts (at most one
  stack per part), each block with any of its 24 axis-aligned orientations, like
  the stacking generator's problems; optionally a hand, empty or holding a block.

After settling, every object's pose is read back from the simulation, and the
contacts between objects are recorded in ``scene.meta["contacts"]`` as
``[x, face_of_x, y, face_of_y]`` (faces in each object's own frame, from the
contact normals), which the geometric oracle (``oracle.py``) answers from.
Object sizes are randomised a little so that no feature is constant.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Iterator

import numpy as np

from ocplan.grounding.relations import HAND, TABLE_PARTS, face_of
from ocplan.scene import Scene, SceneObject

TIME_STEP = 1.0 / 240.0
CONTACT_TOLERANCE = 0.004  # metres: closer than this counts as touching
TABLE_SIZE = (0.30, 0.40, 0.04)
TABLE_GAP = 0.01  # the table parts do not touch each other
# The hand: a palm with two fingers hanging below it, open wide enough for every
# object.  Its frame and its recorded box are the palm's (like a robot's tool
# frame): the fingers surround what it holds, so they are left out of the state.
PALM = (0.14, 0.06, 0.02)
FINGER = (0.01, 0.04, 0.07)
HAND_SIZE = PALM
PALM_BOTTOM = -PALM[2] / 2  # z of the palm's underside in the hand frame


def _pybullet():
    """Import pybullet (only the scenes and the oracle need it) without its banner on stdout."""
    import os
    import sys

    if "pybullet" in sys.modules:
        return sys.modules["pybullet"]
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), 1)
            os.dup2(devnull.fileno(), 2)
            import pybullet
    finally:
        for fd, copy in zip((1, 2), saved):
            os.dup2(copy, fd)
            os.close(copy)
    return pybullet


@dataclass
class _Body:
    obj: SceneObject
    uid: int


def quat_from_euler(roll: float, pitch: float, yaw: float) -> tuple[float, float, float, float]:
    """PyBullet's (x, y, z, w) quaternion of R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    )


def _rotation(q) -> np.ndarray:
    from ocplan.grounding.features import quaternion_to_matrix

    return quaternion_to_matrix(q)


def world_extent(obj: SceneObject) -> np.ndarray:
    """Extent of the object's (rotated) bounding box along the world axes."""
    return np.abs(_rotation(obj.quaternion)) @ np.asarray(obj.size)


class Simulation:
    """One PyBullet DIRECT client holding a scene; use as a context manager."""

    def __init__(self) -> None:
        self.p = _pybullet()
        self.client = self.p.connect(self.p.DIRECT)
        self.p.setGravity(0, 0, -9.81, physicsClientId=self.client)
        self.p.setTimeStep(TIME_STEP, physicsClientId=self.client)
        self.bodies: dict[str, _Body] = {}

    def __enter__(self) -> "Simulation":
        return self

    def __exit__(self, *exc) -> None:
        self.p.disconnect(self.client)

    def add(self, obj: SceneObject) -> None:
        p, c = self.p, self.client
        if obj.kind == HAND:
            half_palm = [s / 2 for s in PALM]
            half_finger = [s / 2 for s in FINGER]
            fx = (PALM[0] - FINGER[0]) / 2
            fz = PALM_BOTTOM - FINGER[2] / 2
            shape = p.createCollisionShapeArray(
                [p.GEOM_BOX] * 3,
                halfExtents=[half_palm, half_finger, half_finger],
                collisionFramePositions=[[0, 0, 0], [-fx, 0, fz], [fx, 0, fz]],
                physicsClientId=c,
            )
        elif obj.shape == "cylinder":
            shape = p.createCollisionShape(p.GEOM_CYLINDER, radius=obj.size[0] / 2, height=obj.size[2], physicsClientId=c)
        else:
            shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[s / 2 for s in obj.size], physicsClientId=c)
        mass = 0.0 if obj.static else obj.mass
        uid = p.createMultiBody(mass, shape, -1, obj.position, obj.quaternion, physicsClientId=c)
        p.changeDynamics(uid, -1, lateralFriction=0.8, rollingFriction=0.001, spinningFriction=0.001, physicsClientId=c)
        self.bodies[obj.name] = _Body(obj, uid)

    def settle(self, max_steps: int = 720, check_every: int = 40) -> None:
        """Simulate until every dynamic body is at rest (or max_steps)."""
        p, c = self.p, self.client
        dynamic = [b.uid for b in self.bodies.values() if not b.obj.static]
        for step in range(1, max_steps + 1):
            p.stepSimulation(physicsClientId=c)
            if step % check_every == 0:
                at_rest = True
                for uid in dynamic:
                    lin, ang = p.getBaseVelocity(uid, physicsClientId=c)
                    if max(abs(v) for v in lin) > 2e-3 or max(abs(v) for v in ang) > 2e-2:
                        at_rest = False
                        break
                if at_rest:
                    return

    def read_back(self) -> list[SceneObject]:
        """Every object with the pose the simulation gives it now."""
        out = []
        for body in self.bodies.values():
            pos, quat = self.p.getBasePositionAndOrientation(body.uid, physicsClientId=self.client)
            out.append(replace(body.obj, position=tuple(pos), quaternion=tuple(quat)))
        return out

    def contacts(self, tolerance: float = CONTACT_TOLERANCE) -> list[list[str]]:
        """Touching pairs as [x, face_of_x, y, face_of_y], each pair once."""
        p, c = self.p, self.client
        names = list(self.bodies)
        poses = {n: p.getBasePositionAndOrientation(self.bodies[n].uid, physicsClientId=c) for n in names}
        out = []
        for i, a in enumerate(names):
            for b in names[i + 1 :]:
                pts = p.getClosestPoints(self.bodies[a].uid, self.bodies[b].uid, tolerance, physicsClientId=c)
                if not pts:
                    continue
                # contactNormalOnB points from b towards a.
                normal = np.mean([pt[7] for pt in pts], axis=0)
                if np.linalg.norm(normal) < 1e-9:
                    continue
                out.append([a, _face(poses[a][1], -normal), b, _face(poses[b][1], normal)])
        return out


def _face(quaternion, direction: np.ndarray) -> str:
    """The face of an object whose outward normal is closest to a world direction."""
    local = _rotation(quaternion).T @ direction
    axis = int(np.argmax(np.abs(local)))
    return face_of(axis, 1 if local[axis] > 0 else -1)


def contacts_of(scene: Scene, tolerance: float = CONTACT_TOLERANCE) -> list[list[str]]:
    """Contacts of a scene given as poses (e.g. a scene file), without simulating."""
    with Simulation() as sim:
        for obj in scene.objects:
            sim.add(replace(obj, static=True))
        return sim.contacts(tolerance)


# --------------------------------------------------------------- generators
def table_parts(size: tuple[float, float, float] = TABLE_SIZE, gap: float = TABLE_GAP) -> list[SceneObject]:
    """tablel, tablem, tabler side by side along world x, tops at z = 0."""
    sx, sy, sz = size
    return [
        SceneObject(name, "table", "box", ((i - 1) * (sx + gap), 0.0, -sz / 2), (0.0, 0.0, 0.0, 1.0), size, True, 0.0)
        for i, name in enumerate(TABLE_PARTS)
    ]


def _upright_top(obj: SceneObject) -> float:
    return obj.position[2] + world_extent(obj)[2] / 2


def _footprint_radius(obj: SceneObject) -> float:
    e = world_extent(obj)
    return 0.5 * math.hypot(e[0], e[1])


def _place_on(obj: SceneObject, x: float, y: float, surface_z: float) -> SceneObject:
    z = surface_z + world_extent(obj)[2] / 2 + 0.001
    return replace(obj, position=(x, y, z))


def _hand(rng: np.random.Generator, x: float, y: float, z: float) -> SceneObject:
    yaw = rng.uniform(-math.pi, math.pi)
    return SceneObject(HAND, HAND, "box", (x, y, z), quat_from_euler(0, 0, yaw), HAND_SIZE, True, 0.0)


def _held(obj: SceneObject, hand: SceneObject) -> SceneObject:
    """The object held under the palm, its top face touching the palm's underside."""
    top = hand.position[2] + PALM_BOTTOM
    z = top - world_extent(obj)[2] / 2
    return replace(obj, position=(hand.position[0], hand.position[1], z), static=True)


def _simulate(objects: list[SceneObject], meta: dict) -> Scene | None:
    """Settle the objects; None when something fell off the table."""
    with Simulation() as sim:
        for obj in objects:
            sim.add(obj)
        sim.settle()
        settled = sim.read_back()
        if any(o.position[2] < -0.03 for o in settled if not o.static):
            return None
        meta = dict(meta, contacts=sim.contacts())
    # Restore the generator's own order and the static flag as the scene file stores it.
    return Scene(tuple(settled), meta)


def _free_spot(rng, part: SceneObject, radius: float, placed: list[tuple[float, float, float]]):
    half_x, half_y = part.size[0] / 2 - radius, part.size[1] / 2 - radius
    if half_x <= 0 or half_y <= 0:
        return None
    for _ in range(30):
        x = part.position[0] + rng.uniform(-half_x, half_x)
        y = part.position[1] + rng.uniform(-half_y, half_y)
        if all(math.hypot(x - px, y - py) > radius + pr + 0.01 for px, py, pr in placed):
            return x, y
    return None


def _paper_objects(rng: np.random.Generator) -> list[SceneObject]:
    cup_d, bottle_d = rng.uniform(0.06, 0.07), rng.uniform(0.075, 0.085)
    return [
        SceneObject("cup", "cup", "cylinder", (0, 0, 0), (0, 0, 0, 1), (cup_d, cup_d, rng.uniform(0.08, 0.10)), False, 0.15),
        SceneObject(
            "bottle", "bottle", "cylinder", (0, 0, 0), (0, 0, 0, 1), (bottle_d, bottle_d, rng.uniform(0.20, 0.24)), False, 0.4
        ),
        SceneObject(
            "block",
            "block",
            "box",
            (0, 0, 0),
            (0, 0, 0, 1),
            (rng.uniform(0.05, 0.06), rng.uniform(0.05, 0.06), rng.uniform(0.035, 0.045)),
            False,
            0.1,
        ),
    ]


def _paper_orientation(rng: np.random.Generator, obj: SceneObject) -> SceneObject:
    yaw = rng.uniform(-math.pi, math.pi)
    if obj.shape == "cylinder":
        roll = 0.0 if rng.random() < 0.75 else math.pi
    else:
        roll = float(rng.choice([0.0, math.pi / 2, math.pi, -math.pi / 2]))
    return replace(obj, quaternion=quat_from_euler(roll, 0.0, yaw))


def paper_scene(rng: np.random.Generator, p_stack: float = 0.35, p_hand: float = 0.3) -> Scene:
    """One settled scenario of the paper's grounding experiment."""
    while True:
        scene = _try_paper_scene(rng, p_stack, p_hand)
        if scene is not None:
            return scene


def _try_paper_scene(rng, p_stack, p_hand) -> Scene | None:
    tables = table_parts()
    movable = [_paper_orientation(rng, o) for o in _paper_objects(rng)]
    order = list(rng.permutation(len(movable)))
    held_index = order.pop() if rng.random() < p_hand else None
    placed: list[SceneObject] = []
    footprints: list[tuple[float, float, float]] = []
    tops: dict[str, SceneObject] = {}  # objects whose top is free to stack on
    for i in order:
        obj = movable[i]
        if tops and rng.random() < p_stack:
            base = tops.pop(list(tops)[rng.integers(len(tops))])
            jitter = rng.uniform(-0.01, 0.01, size=2)
            obj = _place_on(obj, base.position[0] + jitter[0], base.position[1] + jitter[1], _upright_top(base))
        else:
            part = tables[rng.integers(3)]
            spot = _free_spot(rng, part, _footprint_radius(obj), footprints)
            if spot is None:
                return None
            obj = _place_on(obj, spot[0], spot[1], 0.0)
            footprints.append((spot[0], spot[1], _footprint_radius(obj)))
        placed.append(obj)
        tops[obj.name] = obj
    highest = max([_upright_top(o) for o in placed], default=0.0)
    x, y = rng.uniform(-0.4, 0.4), rng.uniform(-0.15, 0.15)
    clearance = highest + 0.05 + rng.uniform(0.0, 0.15)
    if held_index is not None:
        held_height = world_extent(movable[held_index])[2]
        hand = _hand(rng, x, y, clearance + held_height - PALM_BOTTOM)
        placed.append(_held(movable[held_index], hand))
    else:
        hand = _hand(rng, x, y, clearance + FINGER[2] - PALM_BOTTOM)
    held = movable[held_index].name if held_index is not None else None
    return _simulate(tables + placed + [hand], {"generator": "paper", "held": held})


def _axis_rotations() -> list[tuple[float, float, float, float]]:
    """The 24 axis-aligned rotations of a box, as quaternions (in a fixed order)."""
    seen, out = set(), []
    for roll in range(4):
        for pitch in range(4):
            for yaw in range(4):
                q = quat_from_euler(roll * math.pi / 2, pitch * math.pi / 2, yaw * math.pi / 2)
                key = tuple(np.round(_rotation(q), 6).ravel())
                if key not in seen:
                    seen.add(key)
                    out.append(q)
    return out


def _quat_multiply(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def stacking_scene(
    rng: np.random.Generator,
    blocks: tuple[str, ...] = ("a", "b", "c", "d"),
    p_hand: float = 0.3,
    p_vary: float = 0.5,
) -> Scene:
    """Blocks in stacks on the table parts, any face down, settled; optionally a hand.

    With probability ``p_vary`` the table parts and block sizes are random and the
    stacks off-centre; otherwise the geometry is the stacking generator's (0.05 m
    cubes at the centre of 0.30 x 0.40 x 0.04 m table parts).
    """
    while True:
        scene = _try_stacking_scene(rng, blocks, p_hand, rng.random() < p_vary)
        if scene is not None:
            return scene


def _try_stacking_scene(rng, blocks, p_hand, vary) -> Scene | None:
    if vary:
        size = (rng.uniform(0.2, 0.4), rng.uniform(0.3, 0.6), rng.uniform(0.02, 0.1))
        tables = table_parts(size, rng.uniform(0.005, 0.03))
    else:
        tables = table_parts()
    rotations = _axis_rotations()
    objs = []
    for name in blocks:
        q = rotations[rng.integers(len(rotations))]
        q = _quat_multiply(quat_from_euler(0, 0, rng.normal(0, 0.05)), q)  # a little yaw noise
        size = tuple(rng.uniform(0.04, 0.07, size=3)) if vary else (0.05, 0.05, 0.05)
        objs.append(SceneObject(name, "block", "box", (0, 0, 0), q, size, False, 0.1))
    order = list(rng.permutation(len(objs)))
    held = None
    hand = None
    if rng.random() < p_hand and order:
        held = objs[order.pop()]
    stacks: dict[int, list[SceneObject]] = {}
    for i in order:
        part_index = int(rng.integers(3))
        stacks.setdefault(part_index, []).append(objs[i])
    placed = []
    for part_index, stack in stacks.items():
        part = tables[part_index]
        spread = (0.03, 0.05) if vary else (0.005, 0.005)
        x = part.position[0] + rng.uniform(-spread[0], spread[0])
        y = part.position[1] + rng.uniform(-spread[1], spread[1])
        surface = 0.0
        for obj in stack:
            jitter = rng.uniform(-0.005, 0.005, size=2)
            obj = _place_on(obj, x + jitter[0], y + jitter[1], surface)
            surface = _upright_top(obj)
            placed.append(obj)
    highest = max([_upright_top(o) for o in placed], default=0.0)
    if held is not None or rng.random() < p_hand:
        x, y = rng.uniform(-0.4, 0.4), rng.uniform(-0.15, 0.15)
        clearance = highest + 0.05 + rng.uniform(0.0, 0.1)
        if held is not None:
            hand = _hand(rng, x, y, clearance + world_extent(held)[2] - PALM_BOTTOM)
            placed.append(_held(held, hand))
        else:
            hand = _hand(rng, x, y, clearance + FINGER[2] - PALM_BOTTOM)
    extra = [hand] if hand is not None else []
    return _simulate(tables + placed + extra, {"generator": "stacking", "held": held.name if held else None})


def scene_stream(kind: str, seed: int, count: int) -> Iterator[Scene]:
    """``count`` scenes of a kind ("paper" or "stacking") from one seed."""
    rng = np.random.default_rng(seed)
    make = paper_scene if kind == "paper" else stacking_scene
    for _ in range(count):
        yield make(rng)


__all__ = ["Simulation", "contacts_of", "paper_scene", "scene_stream", "stacking_scene", "table_parts"]
