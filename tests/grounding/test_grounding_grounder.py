"""The grounder's teacher loop, saving and loading models."""
import json

import numpy as np
import pytest

from ocplan.errors import InputError
from ocplan.grounding.experiment import PAPER_PREDICATES
from ocplan.grounding.grounder import load_models, make_grounder, save_models
from ocplan.grounding.oracle import GeometricOracle
from ocplan.grounding.predicate import ASK
from ocplan.grounding.scenes import scene_stream
from ocplan.scene import save_scene

pytestmark = pytest.mark.physics


@pytest.fixture(scope="module")
def scenes():
    return list(scene_stream("paper", 21, 40))


def test_first_scene_is_all_instructions_then_the_teacher_is_asked_less(scenes):
    oracle = GeometricOracle()
    calls = []

    def teacher(scene, predicate, x, y):
        calls.append((predicate, x, y))
        return oracle(scene, predicate, x, y)

    g = make_grounder(PAPER_PREDICATES, "gmm", n_c=0.005)
    first = g.observe(scenes[0], teacher, truth=oracle)
    # 7 objects: 42 ordered pairs for on and under, 6 for in
    assert first.evaluated == 42 * 2 + 6
    assert first.instructions == first.evaluated == len(calls)
    assert first.performance_index == 0.0
    results = [g.observe(s, teacher, truth=oracle) for s in scenes[1:]]
    assert len(calls) == sum(r.instructions for r in [first] + results)
    late = np.mean([r.instruction_ratio for r in results[-10:]])
    assert late < 0.6
    for r in results:
        assert r.evaluated == r.instructions + sum(
            st["tp"] + st["fp"] + st["tn"] + st["fn"] for st in r.per_predicate.values()
        )
        assert r.misclassified == sum(st["fp"] + st["fn"] for st in r.per_predicate.values())


def test_models_round_trip_through_a_file(scenes, tmp_path):
    oracle = GeometricOracle()
    for method in ("gmm", "kde"):
        g = make_grounder(PAPER_PREDICATES, method, n_c=0.005)
        for s in scenes[:15]:
            g.observe(s, oracle)
        path = tmp_path / f"{method}.json"
        save_models(g, path)
        again = load_models(path)
        assert again.method == method
        a = g.evaluate(scenes[20])
        b = again.evaluate(scenes[20])
        assert [e.atom for e in a] == [e.atom for e in b]
        assert np.allclose([e.p_true for e in a], [e.p_true for e in b], atol=1e-12)
        assert [e.decision for e in a] == [e.decision for e in b]


def test_wrong_models_files_are_clear_input_errors(scenes, tmp_path):
    scene_file = tmp_path / "scene.json"
    save_scene(scenes[0], scene_file)
    with pytest.raises(InputError, match="not an ocplan grounding-models file.*ocplan-scene"):
        load_models(scene_file)
    garbage = tmp_path / "garbage.json"
    garbage.write_text("{not json")
    with pytest.raises(InputError, match="not valid JSON"):
        load_models(garbage)
    binary = tmp_path / "x.npz"
    binary.write_bytes(b"\x89PNG\x00\xff\xfe")
    with pytest.raises(InputError):
        load_models(binary)
    with pytest.raises(InputError, match="models file not found"):
        load_models(tmp_path / "missing.json")
    g = make_grounder(PAPER_PREDICATES, "gmm")
    data = g.to_dict()
    data["predicates"]["on"]["model"] = {"kind": "predicate-model"}  # no params
    broken = tmp_path / "broken.json"
    broken.write_text(json.dumps(data))
    with pytest.raises(InputError, match="corrupt"):
        load_models(broken)


def test_untrained_grounder_asks_everything(scenes):
    g = make_grounder(PAPER_PREDICATES, "kde")
    assert {e.decision for e in g.evaluate(scenes[0])} == {ASK}


def test_unknown_method_is_an_input_error():
    with pytest.raises(InputError, match="unknown grounding method"):
        make_grounder(PAPER_PREDICATES, "svm")


def test_abstract_returns_the_true_atoms(scenes):
    oracle = GeometricOracle()
    g = make_grounder(PAPER_PREDICATES, "gmm", n_c=0.005)
    for s in scenes[:30]:
        g.observe(s, oracle)
    wrong_total = queries = 0
    for target in scenes[30:40]:
        estimates = {e.atom: e for e in g.evaluate(target)}
        truth = {a for a in estimates if oracle(target, *a)}
        with_teacher = g.abstract(target, oracle)
        assert isinstance(with_teacher, frozenset)
        wrong = with_teacher ^ truth
        # the teacher answers the unsure ones, so only confident inferences can be wrong
        assert all(estimates[a].decision != ASK for a in wrong)
        wrong_total += len(wrong)
        queries += len(estimates)
        atoms, unsure = g.abstract_with_unsure(target)
        assert all(e.decision == ASK for e in unsure)
    assert wrong_total / queries < 0.05
