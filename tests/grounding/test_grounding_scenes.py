"""PyBullet scenes and the geometric oracle."""
import numpy as np
import pytest

from ocplan.grounding.oracle import GeometricOracle
from ocplan.grounding.relations import FACES, HAND
from ocplan.grounding.scenes import contacts_of, paper_scene, scene_stream, stacking_scene, world_extent
from ocplan.scene import Scene, SceneObject, load_scene, save_scene

pytestmark = pytest.mark.physics


def _down_face_supported(scene, oracle):
    """Every object that is not static rests on something: its lowest face touches another object."""
    problems = []
    for obj in scene.objects:
        if obj.static:
            continue
        touching = [(f, y) for f in FACES for y in (o.name for o in scene.objects) if y != obj.name and oracle(scene, f, obj.name, y)]
        if not touching:
            problems.append(obj.name)
    return problems


def test_paper_scenes_have_the_paper_objects_and_settle_at_rest():
    scenes = list(scene_stream("paper", 5, 12))
    oracle = GeometricOracle()
    for scene in scenes:
        names = [o.name for o in scene.objects]
        assert names[:3] == ["tablel", "tablem", "tabler"]
        assert set(names) == {"tablel", "tablem", "tabler", "cup", "bottle", "block", "hand"}
        assert scene.get("cup").shape == "cylinder" and scene.get("bottle").shape == "cylinder"
        assert scene.get("bottle").size[2] > scene.get("cup").size[2]
        assert _down_face_supported(scene, oracle) == []
        for o in scene.objects:  # nothing fell off the table
            assert o.position[2] > -0.03 or o.static
        held = scene.meta["held"]
        for y in ("cup", "bottle", "block"):
            assert oracle(scene, "in", HAND, y) == (y == held)


def test_held_object_touches_the_palm_and_nothing_else():
    rng = np.random.default_rng(11)
    scene = next(s for s in (paper_scene(rng, p_hand=1.0) for _ in range(5)) if s.meta["held"])
    oracle = GeometricOracle()
    held = scene.meta["held"]
    assert oracle(scene, "under", HAND, held)  # the palm's underside holds it
    touching = {(f, y) for f in FACES for y in (o.name for o in scene.objects) if oracle(scene, f, held, y)}
    assert {y for _, y in touching} == {HAND}


def test_same_seed_same_scene():
    a = list(scene_stream("paper", 3, 3))
    b = list(scene_stream("paper", 3, 3))
    assert [s.to_json() for s in a] == [s.to_json() for s in b]


def test_stacking_scenes_are_stacks_with_any_face_down():
    oracle = GeometricOracle()
    down_faces = set()
    for scene in scene_stream("stacking", 2, 15):
        blocks = [o for o in scene.objects if o.kind == "block"]
        assert sorted(o.name for o in blocks) == ["a", "b", "c", "d"]
        assert _down_face_supported(scene, oracle) == []
        for t in ("tablel", "tablem", "tabler"):
            on_top = [b.name for b in blocks if oracle(scene, "on", t, b.name)]
            assert len(on_top) <= 1  # one stack per table part
        for b in blocks:
            for f in FACES:
                for y in (o.name for o in scene.objects):
                    if oracle(scene, f, b.name, y) and y != HAND:
                        # contacts are symmetric: y touches b's face f, b touches some face of y
                        assert any(oracle(scene, g, y, b.name) for g in FACES)
            if not b.static:
                lowest = min(FACES, key=lambda f: _world_dir(b, f))
                down_faces.add(lowest)
    assert len(down_faces) >= 4  # orientations vary


def _world_dir(obj, face):
    from ocplan.grounding.features import quaternion_to_matrix
    from ocplan.grounding.relations import FACE_AXIS

    axis, sign = FACE_AXIS[face]
    return sign * quaternion_to_matrix(obj.quaternion)[2, axis]


def test_contacts_of_a_scene_file_match_the_recorded_ones(tmp_path):
    scene = stacking_scene(np.random.default_rng(4))
    path = tmp_path / "s.scene.json"
    save_scene(Scene(scene.objects, {}), path)
    recomputed = contacts_of(load_scene(path))
    def norm(cs):
        return {frozenset([(a, fa), (b, fb)]) for a, fa, b, fb in cs}
    assert norm(recomputed) == norm(scene.meta["contacts"])


def test_oracle_reads_a_hand_made_stack():
    table = SceneObject("tabler", "table", "box", (0, 0, -0.02), (0, 0, 0, 1), (0.3, 0.4, 0.04), True, 0.0)
    # a block with its front face (-y) down: rotated +90 degrees about x
    q = (np.sin(np.pi / 4), 0.0, 0.0, np.cos(np.pi / 4))
    block = SceneObject("a", "block", "box", (0, 0, 0.025), tuple(q), (0.05, 0.05, 0.05))
    scene = Scene((table, block), {})
    oracle = GeometricOracle()
    assert oracle(scene, "on", "tabler", "a")
    assert oracle(scene, "front", "a", "tabler")
    assert not oracle(scene, "under", "a", "tabler")
    assert world_extent(block)[2] == pytest.approx(0.05)
