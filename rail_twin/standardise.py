"""LS-SVMlab's default preprocessing (``prelssvm``; docs/twin.md, "Standardisation").

LS-SVMlab 1.8 ``prelssvm`` labels each column by its number of distinct values D
(``signal_type``), in this order:

* D == 2: binary, mapped to -1 (the smaller value) and +1 (the larger);
* D < sqrt(N): categorical, left unscaled (mean 0, scale 1); so is a constant column;
* else continuous: inputs standardised with the sample standard deviation (N - 1),
  outputs with the population standard deviation (N).

The binary map is kept affine here, z = (x - (lo + hi) / 2) / ((hi - lo) / 2), so that a
Standardiser is always ``(x - mean) / scale`` (the model files store mean and scale, and
spreads back-transform with the scale): it equals ``prelssvm``'s ``pre_bin`` on the two
values; a new value between or beyond them is mapped linearly, where ``pre_bin`` sends every
value other than the smaller to +1 (and ``postlssvm``'s ``post_bin`` thresholds outputs at 0).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np


@dataclasses.dataclass(frozen=True)
class Standardiser:
    """Affine map z = (x - mean) / scale per column; ``categorical`` columns pass unchanged."""

    mean: np.ndarray
    scale: np.ndarray
    categorical: np.ndarray   # bool per column

    @classmethod
    def fit(cls, A: np.ndarray, ddof: int, categorical_rule: bool = True) -> "Standardiser":
        """Fit per column; ``categorical_rule``: LS-SVMlab's binary and categorical labels (else z-score all)."""
        A = np.asarray(A, dtype=float)
        n = A.shape[0]
        mean = A.mean(axis=0)
        scale = A.std(axis=0, ddof=ddof) if n > ddof else np.zeros(A.shape[1])
        cat = np.zeros(A.shape[1], dtype=bool)
        if categorical_rule:
            distinct = [np.unique(A[:, j]) for j in range(A.shape[1])]
            binary = np.array([u.size == 2 for u in distinct], dtype=bool)
            cat = np.array([u.size < math.sqrt(n) for u in distinct], dtype=bool) & ~binary
            if binary.any():       # prelssvm pre_bin: smaller value -> -1, larger -> +1
                lo = np.array([u[0] if u.size == 2 else 0.0 for u in distinct])
                hi = np.array([u[-1] if u.size == 2 else 0.0 for u in distinct])
                mean = np.where(binary, 0.5 * (lo + hi), mean)
                scale = np.where(binary, 0.5 * (hi - lo), scale)
        cat |= ~(scale > 0.0)
        mean = np.where(cat, 0.0, mean)
        scale = np.where(cat, 1.0, scale)
        return cls(mean=mean, scale=scale, categorical=cat)

    def transform(self, A: np.ndarray) -> np.ndarray:
        return (np.asarray(A, dtype=float) - self.mean) / self.scale

    def inverse(self, Z: np.ndarray) -> np.ndarray:
        return np.asarray(Z, dtype=float) * self.scale + self.mean

    def inverse_scale(self, S: np.ndarray) -> np.ndarray:
        """Back-transform of a spread (standard deviation): multiply by the scale only."""
        return np.asarray(S, dtype=float) * self.scale


def fit_inputs(X: np.ndarray) -> Standardiser:
    """Input rule of LS-SVMlab: sample std (N - 1), binary columns to -1/+1, categorical ones unscaled."""
    return Standardiser.fit(X, ddof=1)


def fit_outputs(Y: np.ndarray) -> Standardiser:
    """Output rule of LS-SVMlab: population std (N), binary columns to -1/+1, categorical ones unscaled."""
    return Standardiser.fit(Y, ddof=0)
