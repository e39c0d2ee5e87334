"""Physical states and pair features."""
import math

import numpy as np
import pytest

from ocplan.grounding.features import (
    FeatureMap,
    euler_to_matrix,
    matrix_to_euler,
    object_state,
    quaternion_to_matrix,
    wrap_angle,
)
from ocplan.grounding.scenes import quat_from_euler
from ocplan.scene import SceneObject


def _obj(name, pos, euler, size=(0.05, 0.05, 0.05)):
    return SceneObject(name, "block", "box", pos, quat_from_euler(*euler), size)


@pytest.mark.physics
def test_quaternion_and_euler_conventions_agree_with_pybullet():
    pybullet = pytest.importorskip("pybullet")
    for e in [(0.3, 0.2, -1.0), (math.pi, 0.0, 2.0), (0.1, 1.2, 0.5)]:
        q = pybullet.getQuaternionFromEuler(e)
        assert np.allclose(quat_from_euler(*e), q)
        R = np.array(pybullet.getMatrixFromQuaternion(q)).reshape(3, 3)
        assert np.allclose(quaternion_to_matrix(q), R)
        assert np.allclose(euler_to_matrix(np.array(e)), R)
        assert np.allclose(matrix_to_euler(R), pybullet.getEulerFromQuaternion(q))


def test_state_is_position_orientation_size():
    z = object_state(_obj("a", (1, 2, 3), (0.1, -0.2, 0.3), (0.1, 0.2, 0.3)))
    assert np.allclose(z, [1, 2, 3, 0.1, -0.2, 0.3, 0.1, 0.2, 0.3])


def test_world_difference_wraps_angles_and_normalises():
    fm = FeatureMap("world", ranges=(1, 1, 1, 1, 1, 1, 1, 1, 1))
    a = object_state(_obj("a", (0, 0, 0), (0, 0, 3.1)))
    b = object_state(_obj("b", (0, 0, 0.05), (0, 0, -3.1)))
    f = fm.pair_features(a, b)[0]
    assert f[2] == pytest.approx(-0.05)
    assert f[5] == pytest.approx(wrap_angle(np.array(6.2)), abs=1e-9)
    assert abs(f[5]) < 0.1
    fm2 = FeatureMap("world", ranges=(2, 1, 1, 1, 1, 1, 1, 1, 1))
    c = object_state(_obj("c", (0.5, 0, 0), (0, 0, 0)))
    assert fm2.pair_features(c, a)[0][0] == pytest.approx(0.25)


def test_object_frame_features_do_not_change_when_the_pair_turns_together():
    fm = FeatureMap("object")
    a = _obj("a", (0.0, 0.0, 0.025), (0.0, 0.0, 0.0), (0.05, 0.06, 0.07))
    b = _obj("b", (0.01, 0.0, 0.09), (0.0, 0.0, 0.4), (0.04, 0.05, 0.06))
    base = fm.pair_features(object_state(a), object_state(b))
    # turn both about the world x axis by 90 degrees, and shift them
    R = euler_to_matrix(np.array([math.pi / 2, 0.0, 0.0]))

    def turned(o):
        pos = R @ np.asarray(o.position) + np.array([0.3, -0.1, 0.2])
        Ro = R @ quaternion_to_matrix(o.quaternion)
        e = matrix_to_euler(Ro)
        return SceneObject(o.name, o.kind, o.shape, tuple(pos), quat_from_euler(*e), o.size)

    again = fm.pair_features(object_state(turned(a)), object_state(turned(b)))
    assert np.allclose(base, again, atol=1e-9)


def test_bad_feature_settings_are_rejected():
    with pytest.raises(ValueError):
        FeatureMap("sideways")
    with pytest.raises(ValueError):
        FeatureMap("world", ranges=(1, 1, 1))
