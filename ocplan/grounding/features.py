"""From a scene to predicate inputs: each object's 9-D physical state and pair differences.

An object's physical state is z = (x, y, z, roll, pitch, yaw, sx, sy, sz):
position, orientation (PyBullet's Euler angles, R = Rz(yaw) Ry(pitch) Rx(roll))
and bounding-box size.  A predicate's input for the ordered pair (o1, o2) is
z1 - z2 with the angle differences wrapped to (-pi, pi], divided per dimension
by a range r_k so that the whole physical space has volume V_T = 1 and V_z,
thr_dens and the covariances are in range units (docs/grounding.md section 1).

``frame="world"`` is the paper's difference.  ``frame="object"`` takes the same
difference in o1's own frame: position R1^T (p1 - p2), orientation the Euler
angles of R1^T R2, size s1 - (o2's box extents along o1's axes).  Object-centered
faces are fixed in o1's frame, so this frame is needed when objects lie with any
face down (the stacking scenes); the paper's scenes keep the world frame.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from ocplan.errors import InputError
from ocplan.scene import Scene, SceneObject

N_FEATURES = 9
FRAMES = ("world", "object")
# Default ranges per dimension of the difference (metres, radians, metres): about the
# workspace for positions and sizes.  Angles get 4 turns rather than one: yaw
# differences are uniform and mostly irrelevant to contact, and a wider range
# shrinks them so the models generalise over them (tuned on the paper scenes).
WORLD_RANGES = (1.0, 1.0, 1.0, 8 * math.pi, 8 * math.pi, 8 * math.pi, 0.5, 0.5, 0.5)
OBJECT_RANGES = (0.25, 0.25, 0.25, 1000.0, 1000.0, 1000.0, 0.25, 0.25, 0.25)


def grouped_ranges(position: float, angle: float, size: float) -> tuple[float, ...]:
    """The 9 ranges from one range per group: (x, y, z), (roll, pitch, yaw), (sx, sy, sz)."""
    return (position,) * 3 + (angle,) * 3 + (size,) * 3


def quaternion_to_matrix(q: Sequence[float]) -> np.ndarray:
    x, y, z, w = (float(v) for v in q)
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if n == 0:
        raise ValueError("zero quaternion")
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def matrix_to_euler(R: np.ndarray) -> np.ndarray:
    """(roll, pitch, yaw) with R = Rz(yaw) Ry(pitch) Rx(roll), for a stack of matrices (..., 3, 3)."""
    roll = np.arctan2(R[..., 2, 1], R[..., 2, 2])
    pitch = np.arcsin(np.clip(-R[..., 2, 0], -1.0, 1.0))
    yaw = np.arctan2(R[..., 1, 0], R[..., 0, 0])
    return np.stack([roll, pitch, yaw], axis=-1)


def euler_to_matrix(e: np.ndarray) -> np.ndarray:
    """Inverse of matrix_to_euler, for a stack of angle triples (..., 3)."""
    r, p, y = e[..., 0], e[..., 1], e[..., 2]
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    R = np.empty(e.shape[:-1] + (3, 3))
    R[..., 0, 0] = cy * cp
    R[..., 0, 1] = cy * sp * sr - sy * cr
    R[..., 0, 2] = cy * sp * cr + sy * sr
    R[..., 1, 0] = sy * cp
    R[..., 1, 1] = sy * sp * sr + cy * cr
    R[..., 1, 2] = sy * sp * cr - cy * sr
    R[..., 2, 0] = -sp
    R[..., 2, 1] = cp * sr
    R[..., 2, 2] = cp * cr
    return R


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """Wrap to (-pi, pi]."""
    return np.arctan2(np.sin(a), np.cos(a))


def object_state(obj: SceneObject) -> np.ndarray:
    """The 9-D physical state of one object."""
    euler = matrix_to_euler(quaternion_to_matrix(obj.quaternion))
    return np.concatenate([np.asarray(obj.position, float), euler, np.asarray(obj.size, float)])


def scene_states(scene: Scene) -> dict[str, np.ndarray]:
    """Physical state of every object in the scene, by name."""
    try:
        return {o.name: object_state(o) for o in scene.objects}
    except ValueError as e:
        raise InputError(f"scene has an invalid quaternion: {e}") from None


@dataclass
class FeatureMap:
    """Turns ordered pairs of physical states into normalised predicate inputs."""

    frame: str = "world"
    ranges: tuple[float, ...] = field(default=WORLD_RANGES)
    squash: bool = False  # tanh on the normalised position difference: far pairs all look alike

    def __post_init__(self) -> None:
        if self.frame not in FRAMES:
            raise ValueError(f"frame must be one of {FRAMES}")
        self.ranges = tuple(float(r) for r in self.ranges)
        if len(self.ranges) != N_FEATURES or not all(r > 0 for r in self.ranges):
            raise ValueError(f"ranges must be {N_FEATURES} positive numbers")

    def pair_features(self, first: np.ndarray, second: np.ndarray) -> np.ndarray:
        """Normalised z1 - z2 for rows of states (n, 9) and (n, 9)."""
        first = np.atleast_2d(np.asarray(first, float))
        second = np.atleast_2d(np.asarray(second, float))
        if self.frame == "world":
            diff = first - second
            diff[:, 3:6] = wrap_angle(diff[:, 3:6])
        else:
            R1 = euler_to_matrix(first[:, 3:6])
            R2 = euler_to_matrix(second[:, 3:6])
            R1t = np.swapaxes(R1, 1, 2)
            rel = R1t @ R2
            diff = np.empty_like(first)
            diff[:, 0:3] = np.einsum("nij,nj->ni", R1t, first[:, 0:3] - second[:, 0:3])
            diff[:, 3:6] = matrix_to_euler(rel)
            diff[:, 6:9] = first[:, 6:9] - np.einsum("nij,nj->ni", np.abs(rel), second[:, 6:9])
        out = diff / np.asarray(self.ranges)[None, :]
        if self.squash:
            out[:, 0:3] = np.tanh(out[:, 0:3])
        return out

    def to_dict(self) -> dict[str, Any]:
        return {"frame": self.frame, "ranges": list(self.ranges), "squash": self.squash}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "FeatureMap":
        return cls(frame=data["frame"], ranges=tuple(data["ranges"]), squash=bool(data.get("squash", False)))
