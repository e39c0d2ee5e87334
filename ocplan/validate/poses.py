"""Poses of boxes and cylinders from face-to-face contacts (docs/validation.md section 4).

Rotations are 3x3 numpy arrays (world-from-object).  Every rotation built here
from face names is one of the 24 axis-aligned rotations of a box, with entries
exactly -1, 0 or 1.  Positions are in metres, the world z axis points up.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from ocplan.errors import InputError

AXIS_VECTORS = {
    "+x": (1, 0, 0), "-x": (-1, 0, 0),
    "+y": (0, 1, 0), "-y": (0, -1, 0),
    "+z": (0, 0, 1), "-z": (0, 0, -1),
}
UP = np.array([0.0, 0.0, 1.0])


def axis_vec(axis: str) -> np.ndarray:
    return np.array(AXIS_VECTORS[axis], dtype=float)


def nearest_axis(v: np.ndarray) -> tuple[str, float]:
    """The axis name closest to direction ``v`` and the cosine to it."""
    best, best_dot = "+z", -2.0
    for name, a in AXIS_VECTORS.items():
        d = float(np.dot(v, a))
        if d > best_dot:
            best, best_dot = name, d
    return best, best_dot


def all_rotations() -> list[np.ndarray]:
    """The 24 proper rotations of a cube: signed permutation matrices with det +1."""
    out = []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1, -1), repeat=3):
            m = np.zeros((3, 3))
            for row, (col, s) in enumerate(zip(perm, signs)):
                m[row, col] = s
            if round(np.linalg.det(m)) == 1:
                out.append(m)
    return out


def rotation_from_pairs(pairs: list[tuple[np.ndarray, np.ndarray]], what: str = "orientation") -> np.ndarray:
    """R with R @ local = world for every (local, world) pair of unit vectors.

    Two perpendicular pairs fix R (R = W Lᵀ with right-handed frames [a, b, a×b]);
    further pairs must agree, and a parallel or contradictory pair is an error."""
    first = pairs[0]
    second = None
    for loc, wld in pairs[1:]:
        if abs(float(np.dot(loc, first[0]))) < 1e-9:
            if abs(float(np.dot(wld, first[1]))) > 1e-9:
                raise InputError(f"{what}: faces at right angles map to directions that are not")
            second = (loc, wld)
            break
    if second is None:
        raise InputError(f"{what}: needs two perpendicular faces to fix the rotation")
    L = np.column_stack([first[0], second[0], np.cross(first[0], second[0])])
    W = np.column_stack([first[1], second[1], np.cross(first[1], second[1])])
    R = W @ L.T
    for loc, wld in pairs:
        if np.linalg.norm(R @ loc - wld) > 1e-6:
            raise InputError(f"{what}: the face directions contradict each other (not a rigid rotation)")
    return np.round(R)


def rotation_with_down(local_down: np.ndarray, world_down: np.ndarray = -UP,
                       local_ref: np.ndarray | None = None) -> np.ndarray:
    """A rotation taking ``local_down`` to ``world_down``, with a canonical yaw.

    The yaw is fixed by sending ``local_ref`` (default: the first of the object's
    -y, +x, +y, -x, +z, -z axes perpendicular to ``local_down``) to world -y, or
    +x when world -y is parallel to ``world_down``."""
    if local_ref is None or abs(float(np.dot(local_ref, local_down))) > 1e-9:
        for name in ("-y", "+x", "+y", "-x", "+z", "-z"):
            cand = axis_vec(name)
            if abs(float(np.dot(cand, local_down))) < 1e-9:
                local_ref = cand
                break
    world_ref = axis_vec("-y")
    if abs(float(np.dot(world_ref, world_down))) > 1e-9:
        world_ref = axis_vec("+x")
    return rotation_from_pairs([(local_down, world_down), (local_ref, world_ref)])


@dataclass
class Body:
    """A simulated object: name, shape and full extents along its own axes."""

    name: str
    shape: str = "box"
    size: tuple[float, float, float] = (0.05, 0.05, 0.05)
    mass: float = 0.1
    static: bool = False
    color: tuple[float, float, float, float] | None = None

    @property
    def half(self) -> np.ndarray:
        return np.array(self.size, dtype=float) / 2.0


@dataclass
class Pose:
    position: np.ndarray
    rotation: np.ndarray

    def copy(self) -> "Pose":
        return Pose(self.position.copy(), self.rotation.copy())


def half_extent_along(body: Body, local_axis: np.ndarray) -> float:
    return float(np.abs(local_axis) @ body.half)


def face_center(body: Body, pose: Pose, local_axis: np.ndarray) -> np.ndarray:
    return pose.position + pose.rotation @ (local_axis * body.half)


def face_normal(pose: Pose, local_axis: np.ndarray) -> np.ndarray:
    return pose.rotation @ local_axis


def world_half_extents(body: Body, rotation: np.ndarray) -> np.ndarray:
    return np.abs(rotation) @ body.half


def pose_against(base: Body, base_pose: Pose, base_axis: np.ndarray, other: Body,
                 other_rotation: np.ndarray, offset: np.ndarray | None = None) -> Pose:
    """Pose of ``other`` (with the given rotation) touching face ``base_axis`` of
    ``base`` exactly (gap 0), centred on that face plus an in-plane ``offset``."""
    n = face_normal(base_pose, base_axis)
    c = face_center(base, base_pose, base_axis)
    ext = float(np.abs(n) @ world_half_extents(other, other_rotation))
    p = c + n * ext
    if offset is not None:
        p = p + offset - n * float(np.dot(offset, n))
    return Pose(p, other_rotation.copy())


def quaternion_from_matrix(R: np.ndarray) -> tuple[float, float, float, float]:
    """(x, y, z, w), PyBullet's order."""
    m = R
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = np.sqrt(tr + 1.0) * 2
        w, x, y, z = 0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        w, x, y, z = (m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s
    elif m[1, 1] > m[2, 2]:
        s = np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        w, x, y, z = (m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s
    else:
        s = np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        w, x, y, z = (m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s
    q = np.array([x, y, z, w])
    q = q / np.linalg.norm(q)
    return tuple(float(v) for v in q)


def matrix_from_quaternion(q) -> np.ndarray:
    """Rotation matrix of an (x, y, z, w) quaternion; a zero one is the user's error."""
    from ocplan.grounding.features import quaternion_to_matrix

    if sum(float(v) * float(v) for v in q) < 1e-12:
        raise InputError("zero quaternion")
    return quaternion_to_matrix(q)


def rotation_angle(R1: np.ndarray, R2: np.ndarray) -> float:
    """The angle of the rotation taking R1 to R2, in radians."""
    c = (np.trace(R1.T @ R2) - 1.0) / 2.0
    return float(np.arccos(np.clip(c, -1.0, 1.0)))
