"""Shared pieces of the grounding estimators: errors, input checks, parameters.

The estimators follow scikit-learn's conventions (docs/grounding.md section 5):
hyper-parameters are stored by ``__init__`` under their own names, fitted state
lives in attributes ending in ``_``, and ``fit``/``partial_fit`` return ``self``.
"""
from __future__ import annotations

import inspect
from typing import Any

import numpy as np

from ocplan.errors import OcplanError


class NotFittedError(OcplanError, ValueError):
    """An estimator was asked for a prediction before it saw any sample."""


class ParamsMixin:
    """``get_params``/``set_params`` read off ``__init__``'s signature (sklearn duck typing)."""

    @classmethod
    def _param_names(cls) -> list[str]:
        sig = inspect.signature(cls.__init__)
        return [p for p in sig.parameters if p != "self"]

    def get_params(self, deep: bool = True) -> dict[str, Any]:
        return {name: getattr(self, name) for name in self._param_names()}

    def set_params(self, **params: Any) -> "ParamsMixin":
        valid = set(self._param_names())
        for key, value in params.items():
            if key not in valid:
                raise ValueError(f"invalid parameter {key!r} for {type(self).__name__}")
            setattr(self, key, value)
        return self

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.get_params().items())
        return f"{type(self).__name__}({args})"


def check_array(X: Any, n_features: int | None, who: str) -> np.ndarray:
    """Return X as a finite float64 array of shape (n_samples, n_features)."""
    arr = np.asarray(X, dtype=np.float64)
    if arr.ndim == 1:
        arr = arr.reshape(1, -1)
    if arr.ndim != 2:
        raise ValueError(f"{who}: expected a 2-D array (n_samples, n_features), got {arr.ndim} dimensions")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{who}: input contains NaN or infinity")
    if n_features is not None and arr.shape[1] != n_features:
        raise ValueError(
            f"{who}: X has {arr.shape[1]} features, but the model was fitted with {n_features} features"
        )
    return arr


def logsumexp_rows(a: np.ndarray) -> np.ndarray:
    """log(sum(exp(a), axis=1)) without overflow; rows of -inf give -inf."""
    m = np.max(a, axis=1)
    safe = np.where(np.isfinite(m), m, 0.0)
    with np.errstate(divide="ignore"):
        return safe + np.log(np.sum(np.exp(a - safe[:, None]), axis=1))
