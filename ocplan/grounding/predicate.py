"""PredicateModel: one predicate's positive and negative density models and its decision rule.

With n+(z) = V_z * n_T+ * p+(z) (and n- alike), n = n+ + n- and
n0 = max(0, n_c - n), the paper's density-estimate probability and confidence are

    P+(z) = (n+ + n0 * c) / (n + n0)        delta(z) = n / (n + n0)

with c the prior probability of a positive (by default the observed positive
rate, 0.5 before any label).  ``decide`` asks the teacher when delta < thr_confidence;
otherwise P+ >= thr_prob is true, P+ <= 1 - thr_prob is false, and the band in
between is asked (``band="ask"``) or taken as false (``band="false"``).
"""
from __future__ import annotations

import math
from typing import Any, Callable

import numpy as np

from ocplan.grounding.base import NotFittedError, ParamsMixin, check_array
from ocplan.grounding.online_gmm import OnlineGMM

FALSE, TRUE, ASK = 0, 1, -1
BANDS = ("ask", "false")


class PredicateModel(ParamsMixin):
    """Binary classifier from two density models (G+ for true labels, G- for false ones)."""

    classes_ = (False, True)

    def __init__(
        self,
        model_factory: Callable[[], Any] = OnlineGMM,
        n_c: float = 0.005,  # calibrated with V_z = 1e-9 in range units (docs/grounding.md section 2)
        v_z: float = 1e-9,
        thr_confidence: float = 0.7,
        thr_prob: float = 0.8,
        band: str = "ask",
        prior: float | None = None,
    ):
        self.model_factory = model_factory
        self.n_c = n_c
        self.v_z = v_z
        self.thr_confidence = thr_confidence
        self.thr_prob = thr_prob
        self.band = band
        self.prior = prior

    def _validate_params(self) -> None:
        if not self.n_c > 0:
            raise ValueError("n_c must be positive")
        if not self.v_z > 0:
            raise ValueError("v_z must be positive")
        if not 0.5 <= self.thr_prob <= 1.0:
            raise ValueError("thr_prob must be in [0.5, 1]")
        if not 0.0 <= self.thr_confidence <= 1.0:
            raise ValueError("thr_confidence must be in [0, 1]")
        if self.band not in BANDS:
            raise ValueError(f"band must be one of {BANDS}")
        if self.prior is not None and not 0.0 <= self.prior <= 1.0:
            raise ValueError("prior must be in [0, 1]")

    # ---------------------------------------------------------------- fitting
    def fit(self, X: Any, y: Any) -> "PredicateModel":
        """Forget everything, then learn the labelled rows in order."""
        for name in ("n_features_in_", "positive_", "negative_"):
            self.__dict__.pop(name, None)
        return self.partial_fit(X, y)

    def partial_fit(self, X: Any, y: Any) -> "PredicateModel":
        """Send each row to G+ or G- by its label (rows kept in order)."""
        fitted = hasattr(self, "n_features_in_")
        X = check_array(X, self.n_features_in_ if fitted else None, "PredicateModel.partial_fit")
        y = np.asarray(y).reshape(-1)
        if len(y) != len(X):
            raise ValueError(f"PredicateModel.partial_fit: X has {len(X)} rows but y has {len(y)} labels")
        if y.dtype != bool:
            if not np.all(np.isin(y, (0, 1))):
                raise ValueError("PredicateModel.partial_fit: labels must be booleans (or 0/1)")
            y = y.astype(bool)
        if not fitted:
            self._validate_params()
            self.n_features_in_ = X.shape[1]
            self.positive_ = self.model_factory()
            self.negative_ = self.model_factory()
        if np.any(y):
            self.positive_.partial_fit(X[y])
        if not np.all(y):
            self.negative_.partial_fit(X[~y])
        return self

    @property
    def n_positive_(self) -> int:
        return getattr(self.positive_, "n_samples_seen_", 0) if hasattr(self, "positive_") else 0

    @property
    def n_negative_(self) -> int:
        return getattr(self.negative_, "n_samples_seen_", 0) if hasattr(self, "negative_") else 0

    def is_fitted(self) -> bool:
        return hasattr(self, "n_features_in_") and self.n_positive_ + self.n_negative_ > 0

    # -------------------------------------------------------------- inference
    def _log_counts(self, model: Any, X: np.ndarray) -> np.ndarray:
        if getattr(model, "n_samples_seen_", 0) == 0:
            return np.full(len(X), -np.inf)
        return math.log(self.v_z) + math.log(model.total_count_) + model.score_samples(X)

    def prior_(self) -> float:
        if self.prior is not None:
            return float(self.prior)
        total = self.n_positive_ + self.n_negative_
        return self.n_positive_ / total if total else 0.5

    def expected_counts(self, X: Any) -> tuple[np.ndarray, np.ndarray]:
        """n+(z) and n-(z): expected number of labelled samples like each row."""
        if not self.is_fitted():
            raise NotFittedError("PredicateModel: the model has not seen any labelled sample yet")
        X = check_array(X, self.n_features_in_, "PredicateModel")
        # Cap the logs: beyond e^700 counts the confidence is 1 anyway, and exp would overflow.
        n_pos = np.exp(np.minimum(self._log_counts(self.positive_, X), 700.0))
        n_neg = np.exp(np.minimum(self._log_counts(self.negative_, X), 700.0))
        return n_pos, n_neg

    def probability_and_confidence(self, X: Any) -> tuple[np.ndarray, np.ndarray]:
        """P+(z) (the density-estimate probability) and the confidence delta(z)."""
        n_pos, n_neg = self.expected_counts(X)
        n = n_pos + n_neg
        n0 = np.maximum(0.0, self.n_c - n)
        c = self.prior_()
        with np.errstate(invalid="ignore", over="ignore"):
            # Ratios of huge counts: divide by the larger count first to stay finite.
            scale = np.maximum(n + n0, 1e-300)
            p_true = (n_pos / scale) + (n0 / scale) * c
            delta = n / scale
        return np.clip(p_true, 0.0, 1.0), np.clip(delta, 0.0, 1.0)

    def posterior(self, X: Any) -> np.ndarray:
        """n+ / (n+ + n-): the Bayes posterior with empirical class priors, no small-sample shrinkage.

        Used to decide queries nobody can answer (no teacher at hand); where both
        counts vanish it is the prior c.
        """
        if not self.is_fitted():
            raise NotFittedError("PredicateModel: the model has not seen any labelled sample yet")
        X = check_array(X, self.n_features_in_, "PredicateModel")
        log_pos = self._log_counts(self.positive_, X)
        log_neg = self._log_counts(self.negative_, X)
        both = np.logaddexp(log_pos, log_neg)
        with np.errstate(invalid="ignore"):
            post = np.exp(log_pos - both)
        return np.where(np.isfinite(both), post, self.prior_())

    def predict_proba(self, X: Any) -> np.ndarray:
        """Columns (P(false), P(true)), in ``classes_`` order; rows sum to 1."""
        p_true, _ = self.probability_and_confidence(X)
        return np.column_stack([1.0 - p_true, p_true])

    def confidence(self, X: Any) -> np.ndarray:
        return self.probability_and_confidence(X)[1]

    def predict(self, X: Any) -> np.ndarray:
        return self.predict_proba(X)[:, 1] >= 0.5

    def decide_from(self, p_true: np.ndarray, delta: np.ndarray) -> np.ndarray:
        """TRUE, FALSE or ASK for given probabilities and confidences."""
        out = np.full(len(p_true), ASK, dtype=np.int8)
        confident = delta >= self.thr_confidence
        out[confident & (p_true >= self.thr_prob)] = TRUE
        out[confident & (p_true <= 1.0 - self.thr_prob)] = FALSE
        if self.band == "false":
            out[confident & (out == ASK)] = FALSE
        return out

    def decide(self, X: Any) -> np.ndarray:
        """TRUE (1), FALSE (0) or ASK (-1) per row; an unfitted model asks for every row."""
        if not self.is_fitted():
            return np.full(len(check_array(X, None, "PredicateModel.decide")), ASK, dtype=np.int8)
        return self.decide_from(*self.probability_and_confidence(X))

    # ------------------------------------------------------------ persistence
    def to_dict(self) -> dict[str, Any]:
        params = {k: v for k, v in self.get_params().items() if k != "model_factory"}
        out: dict[str, Any] = {"kind": "predicate-model", "params": params}
        if hasattr(self, "n_features_in_"):
            out["n_features_in"] = self.n_features_in_
            out["positive"] = self.positive_.to_dict()
            out["negative"] = self.negative_.to_dict()
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any], model_factory: Callable[[], Any], model_class: Any) -> "PredicateModel":
        if data.get("kind") != "predicate-model":
            raise ValueError("not a predicate model")
        model = cls(model_factory=model_factory, **data["params"])
        if "n_features_in" in data:
            model._validate_params()
            model.n_features_in_ = int(data["n_features_in"])
            model.positive_ = model_class.from_dict(data["positive"])
            model.negative_ = model_class.from_dict(data["negative"])
        return model
