"""Physics replay of a pick/place plan in PyBullet (DIRECT mode, headless).

For every step the world is rebuilt from scratch from the nominal poses (the
ideal poses the symbolic steps imply), settled briefly, checked, then simulated
under gravity (docs/validation.md, section 3).  Rebuilding per step keeps the replay
deterministic: the same plan gives the same verdict and the same figures.

Before every step (reported only when it fails):
  force     start-at-rest     the scene left by the previous steps (or the scene file) is at rest
Pick(object, grasped face):
  geometry  grasp-face-free   a thin probe just outside the grasped face touches nothing
  geometry  named-contact     the object touches its location with the named faces
  force     supports-nothing  no body presses down on the object
  force     rest-stays        with the object taken away, nothing else moves
Place(object, its face, location, location's face):
  geometry  object-in-hand / object-face-free  the hand holds the object, not at that face
  geometry  location-face-free  the location's face is unobstructed over the footprint
  force     location-face-up    that face points up, so it can carry the object
  geometry  no-interpenetration the placed object overlaps nothing
  force     stays-at-rest       after simulating, every body stayed put (drift thresholds)
  geometry  rests-on-face       and the object still rests on its named face, on the location

pybullet is imported only here.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Sequence

import numpy as np


def _import_pybullet():
    """Import pybullet without its "pybullet build time" banner, which C code
    prints straight to the process's file descriptors."""
    import os
    import sys

    if "pybullet" in sys.modules:
        return sys.modules["pybullet"]
    sys.stdout.flush()
    sys.stderr.flush()
    saved = {fd: os.dup(fd) for fd in (1, 2)}
    try:
        with open(os.devnull, "w") as devnull:
            for fd in saved:
                os.dup2(devnull.fileno(), fd)
            import pybullet
    finally:
        for fd, copy in saved.items():
            os.dup2(copy, fd)
            os.close(copy)
    return pybullet


p = _import_pybullet()

from ocplan.errors import InputError
from ocplan.validate.mapping import PhysicsMapping, StepMeaning
from ocplan.validate.poses import (
    UP, Body, Pose, axis_vec, face_center, matrix_from_quaternion, nearest_axis, pose_against,
    quaternion_from_matrix, rotation_angle, rotation_with_down, world_half_extents,
)
from ocplan.validate.result import CheckOutcome, PhysicsResult, Reason, StepPhysics
from ocplan.validate.world import World

GROUND_Z = -0.5  # a floor far below the table, so a fall ends somewhere


@dataclass(frozen=True)
class PhysicsConfig:
    """Thresholds and engine settings (docs/validation.md, sections 3.3 and 3.4)."""

    time_step: float = 1.0 / 240.0
    settle_s: float = 0.1            # settle the pre-state before measuring the baseline
    hold_s: float = 1.0              # simulate this long after a pick or a place
    max_displacement_m: float = 5e-3
    max_rotation_rad: float = 0.05
    max_speed_mps: float = 1e-2
    penetration_m: float = 1e-3      # deeper overlap than this is interpenetration
    contact_m: float = 1e-3          # closer than this is touching
    probe_thickness_m: float = 2e-3
    probe_gap_m: float = 2e-4        # the probe starts this far outside the face
    probe_shrink: float = 0.9        # in-plane size of the probe relative to the face
    support_force_n: float = 1e-3
    face_up_cos: float = 0.99
    friction: float = 0.8            # lateral friction of every body (effective 0.64)
    solver_iterations: int = 50
    substeps: int | None = None      # None: 4 when a stack is taller than 5 bodies, else 0


class Simulator:
    """One PyBullet DIRECT client, always disconnected on exit."""

    def __init__(self, config: PhysicsConfig, render: bool = False):
        self.config = config
        self.render = render
        self.cid = p.connect(p.DIRECT)
        self.ids: dict[str, int] = {}
        self.names: dict[int, str] = {}
        self._shapes: dict[tuple, int] = {}

    def __enter__(self) -> "Simulator":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        if self.cid is not None:
            p.disconnect(self.cid)
            self.cid = None

    # -------------------------------------------------------------- building

    def reset(self, substeps: int) -> None:
        c = self.config
        p.resetSimulation(physicsClientId=self.cid)
        # resetSimulation keeps some parameters and resets others: set them all
        p.setPhysicsEngineParameter(fixedTimeStep=c.time_step, numSubSteps=substeps,
                                    numSolverIterations=c.solver_iterations,
                                    deterministicOverlappingPairs=1, physicsClientId=self.cid)
        p.setGravity(0, 0, -9.81, physicsClientId=self.cid)
        self.ids, self.names, self._shapes = {}, {}, {}
        ground = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=self.cid)
        gid = p.createMultiBody(0, ground, -1, [0, 0, GROUND_Z], physicsClientId=self.cid)
        p.changeDynamics(gid, -1, lateralFriction=c.friction, physicsClientId=self.cid)
        self.names[gid] = "<floor>"

    def _collision_shape(self, body: Body) -> int:
        key = (body.shape, body.size)
        if key not in self._shapes:
            if body.shape == "cylinder":
                sid = p.createCollisionShape(p.GEOM_CYLINDER, radius=body.size[0] / 2,
                                             height=body.size[2], physicsClientId=self.cid)
            else:
                sid = p.createCollisionShape(p.GEOM_BOX, halfExtents=list(body.half), physicsClientId=self.cid)
            self._shapes[key] = sid
        return self._shapes[key]

    def _visual_shape(self, body: Body) -> int:
        if not self.render:
            return -1
        color = list(body.color or (0.7, 0.7, 0.7, 1))
        if body.shape == "cylinder":
            return p.createVisualShape(p.GEOM_CYLINDER, radius=body.size[0] / 2, length=body.size[2],
                                       rgbaColor=color, physicsClientId=self.cid)
        return p.createVisualShape(p.GEOM_BOX, halfExtents=list(body.half), rgbaColor=color,
                                   physicsClientId=self.cid)

    def add(self, body: Body, pose: Pose) -> int:
        bid = p.createMultiBody(
            baseMass=0.0 if body.static else body.mass,
            baseCollisionShapeIndex=self._collision_shape(body),
            baseVisualShapeIndex=self._visual_shape(body),
            basePosition=list(pose.position), baseOrientation=list(quaternion_from_matrix(pose.rotation)),
            physicsClientId=self.cid,
        )
        p.changeDynamics(bid, -1, lateralFriction=self.config.friction, restitution=0.0,
                         physicsClientId=self.cid)
        self.ids[body.name] = bid
        self.names[bid] = body.name
        return bid

    def build(self, world: World, exclude: str | None = None) -> None:
        self.reset(self._substeps(world))
        # canonical order: static bodies first, then by name
        for name in sorted(world.poses, key=lambda n: (not world.bodies[n].static, n)):
            if name != exclude:
                self.add(world.bodies[name], world.poses[name])

    def _substeps(self, world: World) -> int:
        if self.config.substeps is not None:
            return self.config.substeps
        movable = [n for n in world.poses if not world.bodies[n].static]
        if not movable:
            return 0
        tops = max(world.poses[n].position[2] for n in movable)
        unit = min(world.bodies[n].size[2] for n in movable)
        return 4 if tops / max(unit, 1e-6) > 5 else 0

    def remove(self, name: str) -> None:
        bid = self.ids.pop(name)
        self.names.pop(bid, None)
        p.removeBody(bid, physicsClientId=self.cid)

    # -------------------------------------------------------------- reading

    def step(self, seconds: float) -> None:
        for _ in range(max(1, int(round(seconds / self.config.time_step)))):
            p.stepSimulation(physicsClientId=self.cid)

    def poses(self) -> dict[str, Pose]:
        out = {}
        for name, bid in self.ids.items():
            pos, quat = p.getBasePositionAndOrientation(bid, physicsClientId=self.cid)
            out[name] = Pose(np.array(pos), matrix_from_quaternion(quat))
        return out

    def speeds(self) -> dict[str, float]:
        out = {}
        for name, bid in self.ids.items():
            lin, _ = p.getBaseVelocity(bid, physicsClientId=self.cid)
            out[name] = float(np.linalg.norm(lin))
        return out

    def probe_hits(self, center: np.ndarray, rotation: np.ndarray, half: np.ndarray,
                   against: Sequence[str]) -> list[str]:
        """Names of the bodies that a probe box (not a body) overlaps or touches."""
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=list(half), physicsClientId=self.cid)
        quat = list(quaternion_from_matrix(rotation))
        hits = []
        for name in against:
            pts = p.getClosestPoints(bodyA=-1, bodyB=self.ids[name], distance=0.0,
                                     collisionShapeA=shape, collisionShapePositionA=list(center),
                                     collisionShapeOrientationA=quat, physicsClientId=self.cid)
            if pts:
                hits.append(name)
        return hits

    def min_distance(self, a: str, b: str, within: float) -> float | None:
        pts = p.getClosestPoints(self.ids[a], self.ids[b], distance=within, physicsClientId=self.cid)
        return min(pt[8] for pt in pts) if pts else None

    def downward_loads(self, name: str) -> dict[str, float]:
        """Bodies pressing down on ``name`` and the summed normal force of each (N)."""
        out: dict[str, float] = {}
        bid = self.ids[name]
        # Bullet orders a pair either way; contactNormalOnB points from B towards A
        for as_b, pts in ((True, p.getContactPoints(bodyB=bid, physicsClientId=self.cid)),
                          (False, p.getContactPoints(bodyA=bid, physicsClientId=self.cid))):
            for pt in pts:
                other = self.names.get(pt[1] if as_b else pt[2])
                if other is None or pt[9] <= 0:
                    continue
                towards_other = np.array(pt[7]) * (1.0 if as_b else -1.0)
                if float(towards_other @ UP) > 0.5:   # the other body lies above and presses down
                    out[other] = out.get(other, 0.0) + float(pt[9])
        return {k: v for k, v in out.items() if v > self.config.support_force_n}

    def image(self, world: World, width: int = 320, height: int = 240,
              markers: Sequence[tuple[np.ndarray, tuple]] = ()) -> np.ndarray:
        """An RGB image of the current simulation (TinyRenderer, no display needed)."""
        for pos, color in markers:
            vs = p.createVisualShape(p.GEOM_SPHERE, radius=0.008, rgbaColor=list(color), physicsClientId=self.cid)
            p.createMultiBody(0, -1, vs, list(pos), physicsClientId=self.cid)
        # a white square on each movable body's own "on" (+z) face shows its orientation
        for name, pose in self.poses().items():
            body = world.bodies.get(name)
            if body is None or body.static:
                continue
            half = [body.half[0] * 0.6, body.half[1] * 0.6, 0.0008]
            vs = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=[1, 1, 1, 1],
                                     physicsClientId=self.cid)
            center = pose.position + pose.rotation @ np.array([0, 0, body.half[2] + 0.0008])
            p.createMultiBody(0, -1, vs, list(center), list(quaternion_from_matrix(pose.rotation)),
                              physicsClientId=self.cid)
        statics = [world.poses[n].position for n in world.poses if world.bodies[n].static] or \
            [pose.position for pose in world.poses.values()] or [np.zeros(3)]
        target = np.mean(statics, axis=0) + np.array([0, 0, 0.08])
        span = max(0.3, float(np.ptp(np.array(statics)[:, 0])) + 0.3)
        view = p.computeViewMatrixFromYawPitchRoll(list(target), span * 0.95, 0, -24, 0, 2,
                                                   physicsClientId=self.cid)
        proj = p.computeProjectionMatrixFOV(45, width / height, 0.01, 10, physicsClientId=self.cid)
        _, _, rgba, _, _ = p.getCameraImage(width, height, view, proj, renderer=p.ER_TINY_RENDERER,
                                            lightDirection=[0.4, -0.6, 1.0], shadow=0,
                                            physicsClientId=self.cid)
        return np.reshape(np.array(rgba, dtype=np.uint8), (height, width, 4))[:, :, :3]


# ------------------------------------------------------------------ the replay


class _StepFailed(Exception):
    """Raised inside a step when a later check cannot even be attempted."""


def _face_axis(mapping: PhysicsMapping, face: str | None) -> np.ndarray | None:
    return None if face is None else axis_vec(mapping.face_axis(face))


def _up_face_axis(pose: Pose) -> np.ndarray:
    name, _ = nearest_axis(pose.rotation.T @ UP)
    return axis_vec(name)


def _face_name(mapping: PhysicsMapping, axis: np.ndarray) -> str:
    for name, a in mapping.faces.items():
        if np.array_equal(axis_vec(a), axis):
            return name
    return nearest_axis(axis)[0]


def _probe(body: Body, pose: Pose, local_axis: np.ndarray, cfg: PhysicsConfig,
           footprint: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centre, rotation and half extents of a thin box just outside a face."""
    half = body.half.copy()
    k = int(np.argmax(np.abs(local_axis)))
    probe_half = half * cfg.probe_shrink
    if footprint is not None:   # restrict to the incoming object's footprint (in this body's frame)
        probe_half = np.minimum(probe_half, footprint * cfg.probe_shrink)
    probe_half[k] = cfg.probe_thickness_m / 2
    center_local = local_axis * (half[k] + cfg.probe_gap_m + cfg.probe_thickness_m / 2)
    return pose.position + pose.rotation @ center_local, pose.rotation, probe_half


def _drift(before: dict[str, Pose], after: dict[str, Pose], bodies: dict[str, Body],
           only: Sequence[str] | None = None) -> tuple[float, float, str | None, str | None]:
    """Largest translation and rotation of a movable body, and which bodies."""
    dmax, rmax, dname, rname = 0.0, 0.0, None, None
    for name, pose in after.items():
        if bodies[name].static or name not in before or (only is not None and name not in only):
            continue
        d = float(np.linalg.norm(pose.position - before[name].position))
        r = rotation_angle(before[name].rotation, pose.rotation)
        if d > dmax:
            dmax, dname = d, name
        if r > rmax:
            rmax, rname = r, name
    return dmax, rmax, dname, rname


@dataclass
class _Placement:
    """What a place step puts where: faces, axes (object frames), the contact normal n
    (world frame, pointing away from the location), the object's rotation and, once
    worked out, the offset on the face and the object's pose."""
    obj: str
    loc: str
    body: Body
    loc_body: Body
    loc_pose: Pose
    loc_axis: np.ndarray
    loc_face: str
    n: np.ndarray
    R: np.ndarray
    obj_axis: np.ndarray
    obj_face: str
    grasp_axis: np.ndarray | None
    offset: np.ndarray | None = None
    pose: Pose | None = None


class Replay:
    """Replays steps on a nominal world, one PyBullet rebuild per check."""

    def __init__(self, world: World, mapping: PhysicsMapping, config: PhysicsConfig | None = None,
                 render: bool = False):
        self.world = world.copy()
        self.mapping = mapping
        self.config = config or PhysicsConfig()
        self.sim = Simulator(self.config, render=render)
        self.render = render
        self.images: list[np.ndarray] = []

    def __enter__(self) -> "Replay":
        return self

    def __exit__(self, *exc) -> None:
        self.sim.close()

    def initial_image(self) -> np.ndarray:
        self.sim.build(self.world)
        return self.sim.image(self.world)

    # ------------------------------------------------------------------ steps

    def _known_faces(self, m: StepMeaning, checks: list[CheckOutcome]) -> None:
        """A face argument that names no face (a mistyped step) fails the step."""
        for role in ("grasp_face", "object_face", "location_face"):
            face = getattr(m, role)
            if face is not None and face not in self.mapping.faces:
                checks.append(CheckOutcome("face-name", "geometry", False,
                                           f"{face!r} ({role.replace('_', ' ')}) is not a face of a body "
                                           f"(faces: {', '.join(self.mapping.faces)})"))
                raise _StepFailed

    def pick(self, m: StepMeaning, checks: list[CheckOutcome]) -> tuple[float, float]:
        w, cfg, sim = self.world, self.config, self.sim
        obj = m.object
        self._known_faces(m, checks)
        if w.held is not None:
            checks.append(CheckOutcome("hand-empty", "geometry", False, f"the hand already holds {w.held[0]}"))
            raise _StepFailed
        if obj not in w.poses:
            checks.append(CheckOutcome("object-present", "geometry", False,
                                       f"{obj} is not a body lying in the scene"))
            raise _StepFailed
        body = w.bodies[obj]
        if body.static:
            checks.append(CheckOutcome("object-movable", "force", False, f"{obj} is fixed (static)"))
            raise _StepFailed
        sim.build(w)
        sim.step(cfg.settle_s)
        baseline = sim.poses()
        self._start_at_rest(baseline, checks)
        pose = baseline[obj]
        others = [n for n in sim.ids if n != obj]

        grasp_axis = _face_axis(self.mapping, m.grasp_face)
        if grasp_axis is None:
            grasp_axis = _up_face_axis(pose)
        center, rot, half = _probe(body, pose, grasp_axis, cfg)
        hits = sim.probe_hits(center, rot, half, others)
        face = m.grasp_face or _face_name(self.mapping, grasp_axis)
        checks.append(CheckOutcome("grasp-face-free", "geometry", not hits,
                                   f"face {face} of {obj} is blocked by {', '.join(hits)}" if hits
                                   else f"face {face} of {obj} is free"))
        self._named_contact(m, baseline, checks)

        loads = sim.downward_loads(obj)
        checks.append(CheckOutcome(
            "supports-nothing", "force", not loads,
            (f"{obj} supports " + ", ".join(f"{k} ({v:.3g} N)" for k, v in sorted(loads.items())))
            if loads else f"nothing rests on {obj}", value=sum(loads.values()) if loads else 0.0))

        sim.remove(obj)
        sim.step(cfg.hold_s)
        after = sim.poses()
        speeds = sim.speeds()
        d, r, dn, rn = _drift(baseline, after, w.bodies)
        vmax = max((v for n, v in speeds.items() if not w.bodies[n].static), default=0.0)
        ok = d <= cfg.max_displacement_m and r <= cfg.max_rotation_rad and vmax <= cfg.max_speed_mps
        checks.append(CheckOutcome(
            "rest-stays", "force", ok,
            (f"without {obj}, {dn or rn} moved {d * 1000:.2f} mm / {r:.3f} rad" if not ok
             else f"without {obj} the rest stays put (max {d * 1000:.3f} mm)"), value=d))
        if self.render:
            lifted = Pose(pose.position + np.array([0, 0, 0.12]), pose.rotation)
            sim.add(body, lifted)
            marker = face_center(body, lifted, grasp_axis) + lifted.rotation @ grasp_axis * 0.008
            self.images.append(sim.image(w, markers=[(marker, (1, 0, 0, 1))]))
        w.poses.pop(obj)
        w.held = (obj, face)
        return d, r

    def _start_at_rest(self, baseline: dict[str, Pose], checks: list[CheckOutcome]) -> None:
        """The scene before the step (from the scene file or the previous steps) is at rest."""
        cfg = self.config
        d, r, dn, rn = _drift(self.world.poses, baseline, self.world.bodies)
        ok = d <= cfg.max_displacement_m and r <= cfg.max_rotation_rad
        if not ok:   # reported only when it fails: it is not a check of the step itself
            checks.append(CheckOutcome("start-at-rest", "force", False,
                                       f"before the step the scene is not at rest: {dn or rn} moved "
                                       f"{d * 1000:.2f} mm / {r:.3f} rad in {cfg.settle_s:g} s", value=d))

    def _named_contact(self, m: StepMeaning, baseline: dict[str, Pose], checks: list[CheckOutcome]) -> None:
        """Pick: the object touches its location, with the faces the step names."""
        w, cfg, sim = self.world, self.config, self.sim
        obj, loc = m.object, m.location
        if loc is None or loc not in sim.ids:
            return
        problems = []
        dist = sim.min_distance(obj, loc, cfg.contact_m)
        if dist is None:
            problems.append(f"{obj} does not touch {loc}")
        else:
            for who, face, other in ((obj, m.object_face, loc), (loc, m.location_face, obj)):
                if face is None:
                    continue
                center, rot, half = _probe(w.bodies[who], baseline[who], _face_axis(self.mapping, face), cfg)
                if other not in sim.probe_hits(center, rot, half, [other]):
                    problems.append(f"face {face} of {who} does not touch {other}")
        checks.append(CheckOutcome("named-contact", "geometry", not problems,
                                   "; ".join(problems) if problems else f"{obj} rests against {loc} as named"))

    def place(self, m: StepMeaning, checks: list[CheckOutcome]) -> tuple[float, float]:
        self._known_faces(m, checks)
        held_face = self._check_in_hand_and_location(m, checks)
        t = self._placement(m, held_face, checks)
        self._check_faces_fit(t, checks)
        t.offset = (self._free_spot(t.obj, t.body, t.R, t.loc, t.loc_axis)
                    if m.placement == "free-spot" else None)
        t.pose = pose_against(t.loc_body, t.loc_pose, t.loc_axis, t.body, t.R, t.offset)
        baseline = self._check_location_face_free(t, checks)
        self.sim.add(t.body, t.pose)
        self._check_no_interpenetration(t, checks)
        baseline[t.obj] = t.pose
        attempted = None
        if self.render and not all(c.ok for c in checks):   # show the placement as attempted
            attempted = self._place_image(t, t.pose)
        d, r, after = self._check_stays_at_rest(t, baseline, checks)
        self._check_rests_on_face(t, after, checks)
        if attempted is not None:
            self.images.append(attempted)
        elif self.render:
            self.images.append(self._place_image(t, after[t.obj]))
        self.world.poses[t.obj] = t.pose
        self.world.held = None
        return d, r

    def _check_in_hand_and_location(self, m: StepMeaning, checks: list[CheckOutcome]) -> str:
        """Place: the hand holds the object, the location lies in the scene; the held face."""
        w, obj, loc = self.world, m.object, m.location
        if w.held is None or w.held[0] != obj:
            held = f"holds {w.held[0]}" if w.held else "is empty"
            checks.append(CheckOutcome("object-in-hand", "geometry", False,
                                       f"{obj} is not in the hand (the hand {held})"))
            raise _StepFailed
        if loc not in w.poses:
            checks.append(CheckOutcome("location-present", "geometry", False,
                                       f"{loc} is not a body lying in the scene"))
            raise _StepFailed
        held_face = w.held[1]
        if m.grasp_face is not None and m.grasp_face != held_face:
            checks.append(CheckOutcome("grasp-as-held", "geometry", False,
                                       f"the step says {obj} is held at {m.grasp_face}, it was picked at {held_face}"))
        return held_face

    def _placement(self, m: StepMeaning, held_face: str, checks: list[CheckOutcome]) -> "_Placement":
        """Which face goes against which, and the object's rotation (from the step's orientation,
        else the one that puts the object's face down on the location's face)."""
        w, mp = self.world, self.mapping
        obj, loc = m.object, m.location
        loc_pose = w.poses[loc]
        loc_axis = _face_axis(mp, m.location_face)
        if loc_axis is None:
            loc_axis = _up_face_axis(loc_pose)
        loc_face = m.location_face or _face_name(mp, loc_axis)
        n = loc_pose.rotation @ loc_axis

        R = None
        if m.orientation is not None:
            R = w.orientation_tables.get(m.orientation)
            if R is None:
                raise InputError(f"orientation {m.orientation!r} has no rotation (declare it in "
                                 f"\"orientations\" or give its facts)", source=mp.source)
        obj_axis = _face_axis(mp, m.object_face)
        if obj_axis is None:                      # the face the orientation puts down
            obj_axis = axis_vec(nearest_axis(R.T @ -UP)[0])
        obj_face = m.object_face or _face_name(mp, obj_axis)
        if R is None:
            R = rotation_with_down(obj_axis, -n)
        elif np.linalg.norm(R @ obj_axis + n) > 1e-6:
            checks.append(CheckOutcome("orientation-consistent", "geometry", False,
                                       f"orientation {m.orientation} does not put face {obj_face} of {obj} "
                                       f"against face {loc_face} of {loc}"))
            R = rotation_with_down(obj_axis, -n)
        grasp_axis = axis_vec(mp.face_axis(held_face)) if held_face in mp.faces else None
        return _Placement(obj, loc, w.bodies[obj], w.bodies[loc], loc_pose, loc_axis, loc_face, n,
                          R, obj_axis, obj_face, grasp_axis)

    def _check_faces_fit(self, t: "_Placement", checks: list[CheckOutcome]) -> None:
        """The object's face is not the held one; the location's face points up."""
        cfg = self.config
        face_free = t.grasp_axis is None or not np.array_equal(t.grasp_axis, t.obj_axis)
        checks.append(CheckOutcome("object-face-free", "geometry", face_free,
                                   f"face {t.obj_face} of {t.obj} is free" if face_free else
                                   f"face {t.obj_face} of {t.obj} is where the hand holds it"))
        up = float(t.n @ UP)
        checks.append(CheckOutcome("location-face-up", "force", up >= cfg.face_up_cos,
                                   f"face {t.loc_face} of {t.loc} points up" if up >= cfg.face_up_cos else
                                   f"face {t.loc_face} of {t.loc} does not point up (cos {up:.2f}): "
                                   f"it cannot carry {t.obj}", value=up))

    def _check_location_face_free(self, t: "_Placement", checks: list[CheckOutcome]) -> dict[str, Pose]:
        """Build and settle the scene without the object; probe the location's face under the
        object's footprint. Returns the settled poses."""
        cfg, sim = self.config, self.sim
        sim.build(self.world)
        sim.step(cfg.settle_s)
        baseline = sim.poses()
        self._start_at_rest(baseline, checks)
        # the location's face under the footprint of the incoming object, in loc's frame
        foot = np.abs(t.loc_pose.rotation.T) @ world_half_extents(t.body, t.R)
        center, rot, half = _probe(t.loc_body, baseline[t.loc], t.loc_axis, cfg, footprint=foot)
        if t.offset is not None:
            center = center + t.offset - t.n * float(t.offset @ t.n)
        hits = sim.probe_hits(center, rot, half, [x for x in sim.ids if x != t.loc])
        checks.append(CheckOutcome("location-face-free", "geometry", not hits,
                                   f"face {t.loc_face} of {t.loc} is blocked by {', '.join(hits)}" if hits
                                   else f"face {t.loc_face} of {t.loc} is free"))
        return baseline

    def _check_no_interpenetration(self, t: "_Placement", checks: list[CheckOutcome]) -> None:
        """The object, just added at its pose, overlaps no body deeper than the tolerance."""
        overlaps = []
        for other in self.sim.ids:
            if other == t.obj:
                continue
            dist = self.sim.min_distance(t.obj, other, 0.0)
            if dist is not None and dist < -self.config.penetration_m:
                overlaps.append(f"{other} ({-dist * 1000:.1f} mm)")
        checks.append(CheckOutcome("no-interpenetration", "geometry", not overlaps,
                                   f"{t.obj} would overlap " + ", ".join(overlaps) if overlaps
                                   else f"{t.obj} overlaps nothing"))

    def _check_stays_at_rest(self, t: "_Placement", baseline: dict[str, Pose],
                             checks: list[CheckOutcome]) -> tuple[float, float, dict[str, Pose]]:
        """Simulate the hold time: no body (the placed object included) drifts or keeps moving."""
        w, cfg, sim = self.world, self.config, self.sim
        sim.step(cfg.hold_s)
        after = sim.poses()
        speeds = sim.speeds()
        d, r, dn, rn = _drift(baseline, after, w.bodies)
        vmax = max((v for k, v in speeds.items() if k == t.obj or not w.bodies[k].static), default=0.0)
        ok = d <= cfg.max_displacement_m and r <= cfg.max_rotation_rad and vmax <= cfg.max_speed_mps
        checks.append(CheckOutcome(
            "stays-at-rest", "force", ok,
            (f"after placing {t.obj}, {dn or rn} moved {d * 1000:.2f} mm / {r:.3f} rad" if not ok
             else f"the scene stays at rest (max {d * 1000:.3f} mm, {r:.4f} rad)"), value=d))
        return d, r, after

    def _check_rests_on_face(self, t: "_Placement", after: dict[str, Pose],
                             checks: list[CheckOutcome]) -> None:
        """After the simulation the object still touches the location, with its named face down."""
        down_axis = axis_vec(nearest_axis(after[t.obj].rotation.T @ (-t.n))[0])
        touching = self.sim.min_distance(t.obj, t.loc, self.config.contact_m) is not None
        rests = touching and np.array_equal(down_axis, t.obj_axis)
        checks.append(CheckOutcome(
            "rests-on-face", "geometry", rests,
            f"{t.obj} rests on its face {t.obj_face} on {t.loc}" if rests else
            (f"{t.obj} no longer touches {t.loc}" if not touching else
             f"{t.obj} ended on face {_face_name(self.mapping, down_axis)}, not {t.obj_face}")))

    def _place_image(self, t: "_Placement", pose: Pose) -> np.ndarray:
        """The scene with a marker on the object's held face (or opposite its bottom face)."""
        marker = face_center(t.body, pose, t.grasp_axis if t.grasp_axis is not None else -t.obj_axis)
        return self.sim.image(self.world, markers=[(marker, (1, 0.6, 0.6, 1))])

    def _free_spot(self, obj: str, body: Body, R: np.ndarray, loc: str, loc_axis: np.ndarray) -> np.ndarray:
        """In-plane offset from the centre of a face to the first spot where the object's
        footprint overlaps no other body (centre first, then outwards, row by row)."""
        w = self.world
        loc_body, loc_pose = w.bodies[loc], w.poses[loc]
        n = loc_pose.rotation @ loc_axis
        ext = world_half_extents(body, R)
        face_ext = world_half_extents(loc_body, loc_pose.rotation)
        k = int(np.argmax(np.abs(n)))
        u, v = [i for i in range(3) if i != k]
        step_u, step_v = 2 * ext[u] + 0.01, 2 * ext[v] + 0.01
        nu = max(0, int((face_ext[u] - ext[u]) // step_u))
        nv = max(0, int((face_ext[v] - ext[v]) // step_v))
        spots = sorted(((i * step_u) ** 2 + (j * step_v) ** 2, i, j)
                       for i in range(-nu, nu + 1) for j in range(-nv, nv + 1))
        for _, i, j in spots:
            offset = np.zeros(3)
            offset[u], offset[v] = i * step_u, j * step_v
            cand = pose_against(loc_body, loc_pose, loc_axis, body, R, offset)
            if not any(self._overlaps(cand.position, ext, name) for name in w.poses if name not in (obj, loc)):
                return offset
        return np.zeros(3)   # no room: the centre, where the checks will fail

    def _overlaps(self, center: np.ndarray, ext: np.ndarray, name: str, clearance: float = 0.002) -> bool:
        pose, body = self.world.poses[name], self.world.bodies[name]
        other_ext = world_half_extents(body, pose.rotation)
        return bool(np.all(np.abs(center - pose.position) < ext + other_ext + clearance))

    def other(self) -> None:
        if self.render:
            self.sim.build(self.world)
            self.images.append(self.sim.image(self.world))


def replay_plan(world: World, mapping: PhysicsMapping, steps: Sequence[tuple[str, Sequence[str], Sequence[str], str]],
                config: PhysicsConfig | None = None, render: bool = False) -> tuple[PhysicsResult, list[np.ndarray]]:
    """Replay ``steps`` = (action, schema parameter names, arguments, text as written).

    Returns the result and, with ``render``, one image per replayed step (the
    initial scene first)."""
    cfg = config or PhysicsConfig()
    start = time.perf_counter()
    results: list[StepPhysics] = []
    failed = None
    images: list[np.ndarray] = []
    with Replay(world, mapping, cfg, render=render) as rp:
        if render:
            images.append(rp.initial_image())
        for index, (action, params, args, text) in enumerate(steps, start=1):
            meaning = mapping.step_meaning(action, params, args)
            checks: list[CheckOutcome] = []
            d = r = 0.0
            try:
                if meaning.kind == "pick":
                    d, r = rp.pick(meaning, checks)
                elif meaning.kind == "place":
                    d, r = rp.place(meaning, checks)
                else:
                    rp.other()
            except _StepFailed:
                pass
            sp = StepPhysics(index, text, meaning.kind, tuple(checks), d, r)
            results.append(sp)
            if not sp.ok:
                failed = sp
                break
        images.extend(rp.images)
    seconds = time.perf_counter() - start
    max_d = max((s.max_displacement_m for s in results), default=0.0)
    if failed is None:
        return PhysicsResult(True, tuple(results), max_displacement_m=max_d, scene_source=world.source,
                             seconds=seconds, message="every step is geometrically and force consistent"), images
    first = failed.first_failure()
    reason = Reason.GEOMETRY if first.kind == "geometry" else Reason.FORCE
    return PhysicsResult(False, tuple(results), reason=reason, failed_step=failed.step, action=failed.action,
                         check=first.name, message=first.message, max_displacement_m=max_d,
                         scene_source=world.source, seconds=seconds), images
