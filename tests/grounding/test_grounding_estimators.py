"""Contract tests of the density estimators and the predicate model (docs/grounding.md section 5)."""
import math

import numpy as np
import pytest
from scipy.stats import multivariate_normal

from ocplan.grounding.base import NotFittedError
from ocplan.grounding.kde import KDEModel
from ocplan.grounding.online_gmm import OnlineGMM
from ocplan.grounding.predicate import ASK, FALSE, TRUE, PredicateModel


def _data(n=60, d=3, seed=0):
    rng = np.random.default_rng(seed)
    a = rng.normal(0.0, 0.05, size=(n // 2, d))
    b = rng.normal(0.6, 0.05, size=(n - n // 2, d))
    X = np.vstack([a, b])
    y = np.r_[np.zeros(n // 2, bool), np.ones(n - n // 2, bool)]
    perm = rng.permutation(n)
    return X[perm], y[perm]


DENSITIES = [lambda: OnlineGMM(sigma0=0.05), lambda: KDEModel()]
ALL = DENSITIES + [lambda: PredicateModel(n_c=0.5, v_z=1e-3)]


def _fit(est, X, y):
    return est.fit(X, y) if isinstance(est, PredicateModel) else est.fit(X)


def _partial(est, X, y):
    return est.partial_fit(X, y) if isinstance(est, PredicateModel) else est.partial_fit(X)


@pytest.mark.parametrize("make", ALL)
def test_predict_proba_rows_sum_to_one(make):
    X, y = _data()
    est = _fit(make(), X, y)
    P = est.predict_proba(X + 0.01)
    assert np.allclose(P.sum(axis=1), 1.0, atol=1e-12)


@pytest.mark.parametrize("make", ALL)
def test_fit_equals_partial_fit_over_chunks(make):
    X, y = _data()
    whole = _fit(make(), X, y)
    chunked = make()
    for lo in range(0, len(X), 7):
        _partial(chunked, X[lo : lo + 7], y[lo : lo + 7])
    probe = X + 0.02
    assert np.allclose(whole.predict_proba(probe), chunked.predict_proba(probe), rtol=0, atol=1e-12)
    if not isinstance(whole, PredicateModel):
        assert np.allclose(whole.score_samples(probe), chunked.score_samples(probe), atol=1e-9)


@pytest.mark.parametrize("make", ALL)
def test_predict_before_fit_raises_not_fitted(make):
    with pytest.raises(NotFittedError):
        make().predict_proba(np.zeros((1, 3)))


@pytest.mark.parametrize("make", ALL)
def test_wrong_number_of_features_is_a_value_error(make):
    X, y = _data()
    est = _fit(make(), X, y)
    with pytest.raises(ValueError, match="features"):
        est.predict_proba(np.zeros((2, 4)))
    with pytest.raises(ValueError, match="features"):
        _partial(est, np.zeros((2, 4)), [True, False])


@pytest.mark.parametrize("make", ALL)
def test_params_round_trip(make):
    est = make()
    params = est.get_params()
    clone = type(est)(**params)
    assert clone.get_params() == params
    with pytest.raises(ValueError):
        est.set_params(no_such_parameter=1)


def test_counts_sum_to_samples_seen_without_forgetting():
    X, _ = _data(200, 4)
    g = OnlineGMM(sigma0=0.05).fit(X)
    assert math.isclose(g.counts_.sum(), g.n_samples_seen_, rel_tol=1e-12)
    assert g.n_samples_seen_ == 200


def test_one_component_is_the_sample_mean_and_covariance_plus_the_prior():
    rng = np.random.default_rng(3)
    X = rng.normal(0.0, 0.1, size=(50, 3))
    sigma0 = 0.05
    g = OnlineGMM(thr_dens=0.0, sigma0=sigma0).fit(X)  # thr 0: never a second Gaussian
    assert g.n_components_ == 1
    mean = X.mean(axis=0)
    scatter = (X - mean).T @ (X - mean)
    expected = (sigma0**2 * np.eye(3) + scatter) / len(X)
    assert np.allclose(g.means_[0], mean, atol=1e-12)
    assert np.allclose(g.covariances_[0], expected, atol=1e-12)


def test_starts_with_one_gaussian_and_generates_one_for_a_far_sample():
    g = OnlineGMM(sigma0=0.05).partial_fit(np.zeros((1, 9)))
    assert g.n_components_ == 1
    g.partial_fit(np.full((1, 9), 0.01))  # dense there: absorbed
    assert g.n_components_ == 1
    g.partial_fit(np.full((1, 9), 0.8))  # p < thr_dens there: a new Gaussian
    assert g.n_components_ == 2
    assert np.allclose(g.means_[1], 0.8)


def test_density_is_the_mixture_of_gaussians_with_the_floor():
    X, _ = _data(80, 3)
    g = OnlineGMM(sigma0=0.05, sigma_min=0.01).fit(X)
    z = np.array([[0.1, 0.0, 0.05]])
    expected = sum(
        w * multivariate_normal(m, c + 0.01**2 * np.eye(3)).pdf(z[0])
        for w, m, c in zip(g.weights_, g.means_, g.covariances_)
    )
    assert np.isclose(np.exp(g.score_samples(z)[0]), expected, rtol=1e-9)


def test_kde_density_is_the_mean_of_its_kernels():
    X, _ = _data(40, 2)
    k = KDEModel().fit(X)
    h = k.bandwidth_
    z = np.array([0.05, 0.1])
    expected = np.mean([multivariate_normal(x, np.diag(h**2)).pdf(z) for x in X])
    assert np.isclose(np.exp(k.score_samples(z[None])[0]), expected, rtol=1e-9)
    assert k.n_components_ == 40


def test_gmm_and_kde_survive_a_serialisation_round_trip():
    X, _ = _data(50, 3)
    for est, cls in ((OnlineGMM(sigma0=0.05).fit(X), OnlineGMM), (KDEModel().fit(X), KDEModel)):
        again = cls.from_dict(est.to_dict())
        assert np.allclose(again.score_samples(X), est.score_samples(X), atol=1e-12)


def test_sample_draws_from_the_components():
    X, _ = _data(100, 2)
    g = OnlineGMM(sigma0=0.05, random_state=1).fit(X)
    S, labels = g.sample(500)
    assert S.shape == (500, 2) and labels.shape == (500,)
    assert abs(S.mean() - X.mean()) < 0.05


# ------------------------------------------------------------ PredicateModel
def test_no_nearby_experience_gives_the_prior_and_zero_confidence():
    X, y = _data()
    m = PredicateModel(n_c=5.0, v_z=1e-9).fit(X, y)
    p, delta = m.probability_and_confidence(np.full((1, 3), 50.0))
    assert delta[0] == pytest.approx(0.0, abs=1e-12)
    assert p[0] == pytest.approx(y.mean())
    assert m.decide(np.full((1, 3), 50.0))[0] == ASK


def test_full_confidence_gives_the_bayes_posterior():
    X, y = _data()
    m = PredicateModel(n_c=1e-30, v_z=1.0).fit(X, y)
    z = np.array([[0.25, 0.25, 0.25]])
    n_pos = m.n_positive_ * np.exp(m.positive_.score_samples(z))
    n_neg = m.n_negative_ * np.exp(m.negative_.score_samples(z))
    p, delta = m.probability_and_confidence(z)
    assert delta[0] == 1.0
    assert 0.0 < p[0] < 1.0
    assert p[0] == pytest.approx(n_pos[0] / (n_pos[0] + n_neg[0]), rel=1e-9)


def test_partial_confidence_is_the_m_estimate():
    X, y = _data()
    m = PredicateModel(n_c=1e9, v_z=1.0, prior=0.3).fit(X, y)
    z = np.array([[0.0, 0.0, 0.0]])
    n_pos, n_neg = m.expected_counts(z)
    n = n_pos + n_neg
    p, delta = m.probability_and_confidence(z)
    assert delta[0] == pytest.approx(n[0] / 1e9)
    assert p[0] == pytest.approx(n_pos[0] / 1e9 + (1 - n[0] / 1e9) * 0.3)


def test_decisions_follow_the_thresholds():
    m = PredicateModel(thr_confidence=0.7, thr_prob=0.8)
    p = np.array([0.9, 0.1, 0.5, 0.95])
    d = np.array([0.8, 0.8, 0.8, 0.5])
    assert list(m.decide_from(p, d)) == [TRUE, FALSE, ASK, ASK]
    m.set_params(band="false")
    assert list(m.decide_from(p, d)) == [TRUE, FALSE, FALSE, ASK]


def test_confident_model_classifies_its_clusters():
    X, y = _data(200)
    m = PredicateModel(n_c=0.5, v_z=1e-3).fit(X, y)
    decisions = m.decide(np.array([[0.0, 0.0, 0.0], [0.6, 0.6, 0.6]]))
    assert list(decisions) == [FALSE, TRUE]
    assert list(m.predict(np.array([[0.0, 0.0, 0.0], [0.6, 0.6, 0.6]]))) == [False, True]


def test_labels_must_be_boolean():
    with pytest.raises(ValueError, match="labels"):
        PredicateModel().fit(np.zeros((2, 3)), ["yes", "no"])
    with pytest.raises(ValueError, match="rows"):
        PredicateModel().fit(np.zeros((2, 3)), [True])
