"""Reducing a GMM (``OnlineGMM.reduced``), gzip models files, and the models
``domains/oc`` ships: they ground the generator's scenes exactly."""
import gzip

import numpy as np
import pytest

from ocplan import generate
from ocplan.errors import InputError
from ocplan.grounding.ground import ground_scene
from ocplan.grounding.grounder import load_models, save_models
from ocplan.grounding.online_gmm import OnlineGMM
from ocplan.library import shipped_grounding_models


def _moments(gmm):
    w = gmm.counts_ / gmm.counts_.sum()
    mean = w @ gmm.means_
    d = gmm.means_ - mean
    cov = np.einsum("k,kij->ij", w, gmm.covariances_) + np.einsum("k,ki,kj->ij", w, d, d)
    return gmm.counts_.sum(), mean, cov


@pytest.fixture(scope="module")
def wide_gmm():
    rng = np.random.default_rng(0)
    X = np.vstack([rng.uniform(-1, 1, size=(300, 3)), rng.normal(0.5, 0.02, size=(100, 3))])
    return OnlineGMM(thr_dens=0.5, sigma0=0.05).fit(X), X


def test_reduction_keeps_the_mixtures_moments_and_caps_its_size(wide_gmm):
    gmm, _ = wide_gmm
    assert gmm.n_components_ > 100
    small = gmm.reduced(10)
    assert small.n_components_ == 10
    for a, b in zip(_moments(gmm), _moments(small)):
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12)
    assert small.n_samples_seen_ == gmm.n_samples_seen_
    same = gmm.reduced(gmm.n_components_)
    np.testing.assert_array_equal(same.means_, gmm.means_)
    with pytest.raises(ValueError):
        gmm.reduced(0)


def test_a_reduced_mixture_generalises_at_least_as_well_and_keeps_learning(wide_gmm):
    gmm, X = wide_gmm
    small = gmm.reduced(40)
    rng = np.random.default_rng(1)  # fresh samples of the same distribution
    Y = np.vstack([rng.uniform(-1, 1, size=(300, 3)), rng.normal(0.5, 0.02, size=(100, 3))])
    assert small.score(Y) >= gmm.score(Y)
    # the dense cluster stays dense
    assert small.score_samples(np.full((1, 3), 0.5))[0] > small.score_samples(np.full((1, 3), -0.9))[0] + 2
    small.partial_fit(X[:5])
    assert small.n_samples_seen_ == gmm.n_samples_seen_ + 5


def test_models_files_may_be_gzipped_and_damage_is_one_error(tmp_path):
    models = load_models(shipped_grounding_models())
    plain, packed = tmp_path / "m.json", tmp_path / "m.json.gz"
    save_models(models, plain)
    save_models(models, packed)
    assert gzip.decompress(packed.read_bytes()) == plain.read_bytes()
    assert load_models(packed).to_dict() == load_models(plain).to_dict() == models.to_dict()
    (tmp_path / "cut.json.gz").write_bytes(packed.read_bytes()[:1000])
    with pytest.raises(InputError, match="truncated gzip"):
        load_models(tmp_path / "cut.json.gz")
    (tmp_path / "bad.json.gz").write_bytes(b"\x1f\x8b" + b"\x00" * 50)
    with pytest.raises(InputError, match="gzip"):
        load_models(tmp_path / "bad.json.gz")


def test_the_shipped_models_are_small_and_ground_generated_scenes_exactly():
    path = shipped_grounding_models()
    assert path is not None and path.stat().st_size < 1_000_000
    models = load_models(path)
    for model in models.predicates.values():
        assert model.positive_.n_components_ <= 200 and model.negative_.n_components_ <= 200
    for seed in range(12):
        scene = generate.random_scene(4, seed, "all")
        state = ground_scene(generate.scene_file_content(scene), models)
        assert set(state.facts) == set(generate.oc_init(scene)), seed


@pytest.mark.physics
def test_training_with_max_components_saves_the_models_it_holds(tmp_path):
    from ocplan.grounding.train import train_grounding

    out = tmp_path / "small.json.gz"
    result = train_grounding("stacking", scenes=4, seed=3, max_components=3, out=out)
    for model in result.grounder.predicates.values():
        assert model.negative_.n_components_ <= 3
    assert load_models(out).to_dict() == result.grounder.to_dict()  # rounded before saving
    with pytest.raises(InputError, match="max-components"):
        train_grounding("stacking", scenes=1, method="kde", max_components=3)
