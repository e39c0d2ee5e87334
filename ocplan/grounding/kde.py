"""KDEModel: the Gaussian kernel density baseline (Dearden and Burbridge), OnlineGMM's interface.

Every sample is stored; the density is the mean of one Gaussian kernel per
stored sample with a diagonal bandwidth h_k = max(std_k, sigma_min) * N**(-1/(d+4))
(Scott's factor per dimension, docs/grounding.md section 4).  scipy's ``gaussian_kde`` is not
used because it fails while there are fewer samples than dimensions or a
dimension is constant, which is the normal case early in online learning.
A query costs O(number of stored samples): the time grows as the model learns.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from ocplan.grounding.base import NotFittedError, ParamsMixin, check_array, logsumexp_rows
from ocplan.grounding.online_gmm import LOG_2PI, _per_dim


class KDEModel(ParamsMixin):
    """Gaussian KDE with a per-dimension Scott bandwidth, scaled by ``bandwidth_scale``."""

    def __init__(self, sigma_min: Any = 1e-3, bandwidth_scale: float = 1.0, random_state: int | None = None):
        self.sigma_min = sigma_min
        self.bandwidth_scale = bandwidth_scale
        self.random_state = random_state

    def fit(self, X: Any, y: Any = None) -> "KDEModel":
        self.__dict__.pop("n_features_in_", None)
        return self.partial_fit(X)

    def partial_fit(self, X: Any, y: Any = None) -> "KDEModel":
        fitted = hasattr(self, "n_features_in_")
        X = check_array(X, self.n_features_in_ if fitted else None, "KDEModel.partial_fit")
        if not fitted:
            if not self.bandwidth_scale > 0:
                raise ValueError("bandwidth_scale must be positive")
            self.n_features_in_ = X.shape[1]
            self._floor = _per_dim(self.sigma_min, X.shape[1], "sigma_min")
            self._chunks: list[np.ndarray] = []
            self._data = np.zeros((0, X.shape[1]))
        if len(X):
            self._chunks.append(X.copy())
            self._bandwidth = None  # recomputed lazily
        return self

    @property
    def samples_(self) -> np.ndarray:
        if self._chunks:
            self._data = np.vstack([self._data, *self._chunks])
            self._chunks = []
        return self._data

    @property
    def n_samples_seen_(self) -> int:
        return len(self.samples_) if hasattr(self, "n_features_in_") else 0

    n_components_ = n_samples_seen_

    @property
    def total_count_(self) -> float:
        return float(self.n_samples_seen_)

    @property
    def counts_(self) -> np.ndarray:
        return np.ones(self.n_samples_seen_)

    @property
    def means_(self) -> np.ndarray:
        return self.samples_

    @property
    def weights_(self) -> np.ndarray:
        self._check_fitted("weights_")
        return np.full(self.n_samples_seen_, 1.0 / self.n_samples_seen_)

    @property
    def bandwidth_(self) -> np.ndarray:
        """Kernel standard deviation per dimension."""
        self._check_fitted("bandwidth_")
        if self._bandwidth is None:
            data = self.samples_
            n, d = data.shape
            spread = np.maximum(data.std(axis=0), self._floor)
            self._bandwidth = self.bandwidth_scale * spread * n ** (-1.0 / (d + 4))
            self._bandwidth = np.maximum(self._bandwidth, np.maximum(self._floor, 1e-12))
        return self._bandwidth

    def _check_fitted(self, who: str) -> None:
        if not hasattr(self, "n_features_in_") or self.n_samples_seen_ == 0:
            raise NotFittedError(f"KDEModel.{who}: the model has not seen any sample yet")

    def _kernel_log_density(self, X: np.ndarray) -> np.ndarray:
        h = self.bandwidth_
        data = self.samples_
        diff = (X[:, None, :] - data[None, :, :]) / h
        return -0.5 * (np.sum(diff * diff, axis=2) + self.n_features_in_ * LOG_2PI) - np.sum(np.log(h))

    def score_samples(self, X: Any) -> np.ndarray:
        self._check_fitted("score_samples")
        X = check_array(X, self.n_features_in_, "KDEModel.score_samples")
        return logsumexp_rows(self._kernel_log_density(X)) - math.log(self.n_samples_seen_)

    def score(self, X: Any, y: Any = None) -> float:
        return float(np.mean(self.score_samples(X)))

    def predict_proba(self, X: Any) -> np.ndarray:
        """Responsibilities of the kernels (one per stored sample)."""
        self._check_fitted("predict_proba")
        X = check_array(X, self.n_features_in_, "KDEModel.predict_proba")
        k = self._kernel_log_density(X)
        return np.exp(k - logsumexp_rows(k)[:, None])

    def predict(self, X: Any) -> np.ndarray:
        return np.argmax(self.predict_proba(X), axis=1)

    def sample(self, n_samples: int = 1) -> tuple[np.ndarray, np.ndarray]:
        self._check_fitted("sample")
        rng = np.random.default_rng(self.random_state)
        labels = rng.integers(0, self.n_samples_seen_, size=n_samples)
        return self.samples_[labels] + rng.normal(size=(n_samples, self.n_features_in_)) * self.bandwidth_, labels

    def to_dict(self) -> dict[str, Any]:
        params = {k: (np.asarray(v).tolist() if isinstance(v, np.ndarray) else v) for k, v in self.get_params().items()}
        out: dict[str, Any] = {"kind": "kde", "params": params}
        if hasattr(self, "n_features_in_"):
            out["state"] = {"n_features_in": self.n_features_in_, "samples": self.samples_.tolist()}
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "KDEModel":
        if data.get("kind") != "kde":
            raise ValueError(f"not a kde model (kind {data.get('kind')!r})")
        model = cls(**data["params"])
        state = data.get("state")
        if state is not None:
            d = int(state["n_features_in"])
            samples = np.asarray(state["samples"], dtype=np.float64).reshape(-1, d)
            model.partial_fit(np.zeros((0, d)))
            model.partial_fit(samples)
        return model
