"""Batched dense linear algebra that never lets one bad matrix spoil a batch."""

from __future__ import annotations

import numpy as np


def batched_solve(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve ``A[i] x[i] = b[i]`` for ``A (B, N, N)`` and ``b (B, N, r)``; NaN rows where singular.

    One LAPACK call for the batch; only when some matrix is exactly singular does it fall back
    to solving matrix by matrix, so that the others still get their solution.
    """
    try:
        return np.linalg.solve(A, b)
    except np.linalg.LinAlgError:
        out = np.full(b.shape, np.nan, dtype=np.result_type(A, b))
        for i in range(A.shape[0]):
            try:
                out[i] = np.linalg.solve(A[i], b[i])
            except np.linalg.LinAlgError:
                pass
        return out


def max_norm(X: np.ndarray) -> np.ndarray:
    """Row-wise max-abs norm of ``X (B, N)``."""
    return np.abs(X).max(axis=1) if X.shape[1] else np.zeros(X.shape[0])


def condition_numbers(A: np.ndarray) -> np.ndarray:
    """2-norm condition numbers of ``A (B, N, N)`` (``inf`` for singular or non-finite matrices)."""
    out = np.full(A.shape[0], np.inf)
    finite = np.isfinite(A).all(axis=(1, 2))
    if finite.any():
        s = np.linalg.svd(A[finite], compute_uv=False)
        with np.errstate(divide="ignore"):
            out[finite] = np.where(s[:, -1] > 0, s[:, 0] / s[:, -1], np.inf)
    return out
