"""OnlineGMM: a Gaussian mixture learned one sample at a time (docs/grounding.md section 3).

Each sample is either absorbed by the existing Gaussians with one incremental EM
step (responsibilities, then the exact weighted mean/covariance recursion), or,
when the mixture density at the sample is below ``thr_dens``, it starts a new
Gaussian (mean = the sample, covariance = ``sigma0**2``, soft count 1).  The model
starts empty; its first sample creates the first Gaussian ("start with K = 1").

Densities are evaluated with ``Sigma + diag(sigma_min**2)`` (a floor that keeps
degenerate dimensions finite); the raw statistics stay exact.  Everything is in
the log domain.  Because the update is per sample, ``fit`` depends on the order
of the rows, and ``partial_fit`` over chunks equals one ``fit`` over all rows.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np
from ocplan.grounding.base import NotFittedError, ParamsMixin, check_array, logsumexp_rows

LOG_2PI = math.log(2.0 * math.pi)


def _per_dim(value: Any, d: int, name: str) -> np.ndarray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim == 0:
        arr = np.full(d, float(arr))
    if arr.shape != (d,) or not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ValueError(f"{name} must be a non-negative number or {d} of them")
    return arr


class OnlineGMM(ParamsMixin):
    """Incremental Gaussian mixture with Gaussian generation.

    Parameters: ``thr_dens`` (create a Gaussian when p(z) < thr_dens), ``sigma0``
    (standard deviation of a new Gaussian, scalar or per dimension),
    ``sigma_min`` (covariance floor), ``forgetting`` (lambda, 1 = none),
    ``eps_w`` (responsibilities below it are skipped), ``random_state`` (for
    ``sample``).
    """

    def __init__(
        self,
        thr_dens: float = 5e-4,
        sigma0: Any = 0.05,
        sigma_min: Any = 1e-3,
        forgetting: float = 1.0,
        eps_w: float = 1e-12,
        random_state: int | None = None,
    ):
        self.thr_dens = thr_dens
        self.sigma0 = sigma0
        self.sigma_min = sigma_min
        self.forgetting = forgetting
        self.eps_w = eps_w
        self.random_state = random_state

    # ----------------------------------------------------------------- fitting
    def fit(self, X: Any, y: Any = None) -> "OnlineGMM":
        """Forget everything, then absorb the rows of X in order (order matters)."""
        self._reset()
        return self.partial_fit(X)

    def partial_fit(self, X: Any, y: Any = None) -> "OnlineGMM":
        """Absorb the rows of X, one online update each, in order."""
        fitted = hasattr(self, "n_features_in_")
        X = check_array(X, self.n_features_in_ if fitted else None, "OnlineGMM.partial_fit")
        if not fitted:
            self._start(X.shape[1])
        for z in X:
            self._update(z)
        return self

    def _reset(self) -> None:
        for name in ("n_features_in_", "n_samples_seen_", "counts_", "means_", "covariances_"):
            self.__dict__.pop(name, None)

    def _start(self, d: int) -> None:
        if not (self.thr_dens >= 0):
            raise ValueError("thr_dens must be >= 0")
        if not (0.0 < self.forgetting <= 1.0):
            raise ValueError("forgetting must be in (0, 1]")
        self._sigma0 = _per_dim(self.sigma0, d, "sigma0")
        if np.any(self._sigma0 <= 0):
            raise ValueError("sigma0 must be positive")
        self._floor = _per_dim(self.sigma_min, d, "sigma_min") ** 2
        self._log_thr = math.log(self.thr_dens) if self.thr_dens > 0 else -math.inf
        self.n_features_in_ = d
        self.n_samples_seen_ = 0
        self.counts_ = np.zeros(0)
        self.means_ = np.zeros((0, d))
        self.covariances_ = np.zeros((0, d, d))
        self._prec_chol = np.zeros((0, d, d))  # inverse Cholesky factor of Sigma + floor
        self._half_logdet = np.zeros(0)  # sum(log(diag(L)))

    def _factor(self, cov: np.ndarray) -> tuple[np.ndarray, float]:
        """Inverse Cholesky factor and half log-determinant of cov + floor, with jitter on failure."""
        eff = cov + np.diag(self._floor)
        jitter = 0.0
        for _ in range(6):
            try:
                L = np.linalg.cholesky(eff + jitter * np.eye(len(eff)))
                break
            except np.linalg.LinAlgError:
                jitter = 1e-12 if jitter == 0.0 else jitter * 10.0
        else:
            raise np.linalg.LinAlgError("OnlineGMM: covariance is not positive definite even with jitter")
        # np.linalg.inv of a 9x9 triangle: scipy's solve_triangular is ~100x slower here.
        prec = np.tril(np.linalg.inv(L))
        return prec, float(np.sum(np.log(np.diag(L))))

    def _create(self, z: np.ndarray) -> None:
        cov = np.diag(self._sigma0**2)
        prec, hld = self._factor(cov)
        self.counts_ = np.append(self.counts_, 1.0)
        self.means_ = np.vstack([self.means_, z[None, :]])
        self.covariances_ = np.concatenate([self.covariances_, cov[None]], axis=0)
        self._prec_chol = np.concatenate([self._prec_chol, prec[None]], axis=0)
        self._half_logdet = np.append(self._half_logdet, hld)

    def _component_log_density(self, X: np.ndarray) -> np.ndarray:
        """log N(x; mu_j, Sigma_j + floor) for every row and component, shape (n, K)."""
        diff = X[:, None, :] - self.means_[None, :, :]
        y = np.einsum("kij,nkj->nki", self._prec_chol, diff)
        maha = np.sum(y * y, axis=2)
        return -0.5 * (self.n_features_in_ * LOG_2PI + maha) - self._half_logdet[None, :]

    def _update(self, z: np.ndarray) -> None:
        self.n_samples_seen_ += 1
        if len(self.counts_) == 0:
            self._create(z)
            return
        log_w = np.log(self.counts_ / self.counts_.sum())
        joint = self._component_log_density(z[None, :])[0] + log_w
        log_p = float(logsumexp_rows(joint[None, :])[0])
        if log_p < self._log_thr:  # Gaussian generation: the sample goes wholly to a new Gaussian
            self._create(z)
            return
        resp = np.exp(joint - log_p)
        for j in np.nonzero(resp > self.eps_w)[0]:
            w = float(resp[j])
            s0 = self.counts_[j] * (self.forgetting**w) + w
            om = w / s0
            mu = self.means_[j]
            step = om * (z - mu)
            mu_new = mu + step
            e = z - mu_new
            cov = (1.0 - om) * (self.covariances_[j] + np.outer(step, step)) + om * np.outer(e, e)
            cov = 0.5 * (cov + cov.T)
            self.counts_[j] = s0
            self.means_[j] = mu_new
            self.covariances_[j] = cov
            self._prec_chol[j], self._half_logdet[j] = self._factor(cov)

    # ------------------------------------------------------------- inference
    def _check_fitted(self, who: str) -> None:
        if not hasattr(self, "n_features_in_") or len(self.counts_) == 0:
            raise NotFittedError(f"{type(self).__name__}.{who}: the model has not seen any sample yet")

    @property
    def n_components_(self) -> int:
        return len(self.counts_) if hasattr(self, "counts_") else 0

    @property
    def weights_(self) -> np.ndarray:
        self._check_fitted("weights_")
        return self.counts_ / self.counts_.sum()

    @property
    def total_count_(self) -> float:
        """Soft number of samples the mixture represents (n_T in the paper)."""
        return float(self.counts_.sum()) if hasattr(self, "counts_") else 0.0

    def _weighted_log_density(self, X: np.ndarray) -> np.ndarray:
        return self._component_log_density(X) + np.log(self.weights_)[None, :]

    def score_samples(self, X: Any) -> np.ndarray:
        """log p(x) for every row of X."""
        self._check_fitted("score_samples")
        X = check_array(X, self.n_features_in_, "OnlineGMM.score_samples")
        return logsumexp_rows(self._weighted_log_density(X))

    def score(self, X: Any, y: Any = None) -> float:
        return float(np.mean(self.score_samples(X)))

    def predict_proba(self, X: Any) -> np.ndarray:
        """Responsibilities of the Gaussians for every row, shape (n, n_components_)."""
        self._check_fitted("predict_proba")
        X = check_array(X, self.n_features_in_, "OnlineGMM.predict_proba")
        joint = self._weighted_log_density(X)
        return np.exp(joint - logsumexp_rows(joint)[:, None])

    def predict(self, X: Any) -> np.ndarray:
        return np.argmax(self.predict_proba(X), axis=1)

    def sample(self, n_samples: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """Draw n_samples points; returns (X, component labels)."""
        self._check_fitted("sample")
        rng = np.random.default_rng(self.random_state)
        labels = rng.choice(self.n_components_, size=n_samples, p=self.weights_)
        eff = self.covariances_ + np.diag(self._floor)[None]
        X = np.array([rng.multivariate_normal(self.means_[k], eff[k]) for k in labels]).reshape(n_samples, -1)
        return X, labels

    # ------------------------------------------------------------ reduction
    def reduced(self, max_components: int) -> "OnlineGMM":
        """A copy with at most ``max_components`` Gaussians, merged greedily.

        Each step merges the pair whose moment-preserving merge (same count,
        mean and covariance as the pair together) loses the least, by Runnalls'
        upper bound on the KL divergence of the mixture before and after:
        ``((w_i + w_j) log|S_ij| - w_i log|S_i| - w_j log|S_j|) / 2``, on the
        floored covariances the densities use.  Gaussian generation leaves
        hundreds of one-sample Gaussians in a model of a wide region (the
        "not touching" side of a face predicate); merged, they are a few
        broad ones.  The copy keeps learning like any OnlineGMM."""
        self._check_fitted("reduced")
        if max_components < 1:
            raise ValueError("max_components must be at least 1")
        out = OnlineGMM(**self.get_params())
        out._start(self.n_features_in_)
        out.n_samples_seen_ = self.n_samples_seen_
        w, mu, cov = self.counts_.copy(), self.means_.copy(), self.covariances_.copy()
        alive = np.ones(len(w), dtype=bool)
        floor = np.diag(self._floor)

        def logdet(c: np.ndarray) -> np.ndarray:
            return np.linalg.slogdet(c + floor)[1]

        def merged(i: int, js: np.ndarray):
            wij = w[i] + w[js]
            a, b = (w[i] / wij)[:, None], (w[js] / wij)[:, None]
            m = a * mu[i] + b * mu[js]
            d = mu[i] - mu[js]
            c = a[:, :, None] * cov[i] + b[:, :, None] * cov[js] + (a * b)[:, :, None] * d[:, :, None] * d[:, None, :]
            return wij, m, c

        own = logdet(cov)

        def costs(i: int) -> np.ndarray:
            row = np.full(len(w), np.inf)
            js = np.nonzero(alive)[0]
            js = js[js != i]
            if len(js):
                wij, _, c = merged(i, js)
                row[js] = 0.5 * (wij * logdet(c) - w[i] * own[i] - w[js] * own[js])
            return row

        if alive.sum() > max_components:
            cost = np.array([costs(i) for i in range(len(w))])
            while alive.sum() > max_components:
                i, j = np.unravel_index(int(np.argmin(cost)), cost.shape)
                wij, m, c = merged(i, np.array([j]))
                w[i], mu[i], cov[i] = wij[0], m[0], 0.5 * (c[0] + c[0].T)
                own[i] = logdet(cov[i][None])[0]
                alive[j] = False
                cost[j, :] = cost[:, j] = np.inf
                cost[i, :] = costs(i)
                cost[:, i] = cost[i, :]
        keep = np.nonzero(alive)[0]
        out._set_components(w[keep], mu[keep], cov[keep])
        return out

    def _set_components(self, counts: np.ndarray, means: np.ndarray, covariances: np.ndarray) -> None:
        """Replace the Gaussians (soft counts, means, raw covariances) and their factors."""
        K, d = len(counts), self.n_features_in_
        self.counts_ = np.asarray(counts, dtype=np.float64).reshape(K)
        self.means_ = np.asarray(means, dtype=np.float64).reshape(K, d)
        self.covariances_ = np.asarray(covariances, dtype=np.float64).reshape(K, d, d)
        factors = [self._factor(c) for c in self.covariances_]
        self._prec_chol = np.array([f[0] for f in factors]).reshape(K, d, d)
        self._half_logdet = np.array([f[1] for f in factors]).reshape(K)

    # --------------------------------------------------------- persistence
    def to_dict(self) -> dict[str, Any]:
        params = {k: (np.asarray(v).tolist() if isinstance(v, np.ndarray) else v) for k, v in self.get_params().items()}
        out: dict[str, Any] = {"kind": "online-gmm", "params": params}
        if hasattr(self, "n_features_in_"):
            out["state"] = {
                "n_features_in": self.n_features_in_,
                "n_samples_seen": self.n_samples_seen_,
                "counts": self.counts_.tolist(),
                "means": self.means_.tolist(),
                "covariances": self.covariances_.tolist(),
            }
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "OnlineGMM":
        if data.get("kind") != "online-gmm":
            raise ValueError(f"not an online-gmm model (kind {data.get('kind')!r})")
        model = cls(**data["params"])
        state = data.get("state")
        if state is not None:
            d = int(state["n_features_in"])
            model._start(d)
            model.n_samples_seen_ = int(state["n_samples_seen"])
            counts = np.asarray(state["counts"], dtype=np.float64).reshape(-1)
            model._set_components(counts, state["means"], state["covariances"])
        return model
