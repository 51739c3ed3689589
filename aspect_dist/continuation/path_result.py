"""The frozen outcome of one tracked path."""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np


class ReturnCode(str, Enum):
    """How a path ended."""

    NONSINGULAR = "nonsingular"   # a finite, regular solution
    SINGULAR = "singular"         # a finite solution where the Jacobian is singular
    AT_INFINITY = "at_infinity"   # the path diverged (its homogenizing coordinate went to zero)
    FAILED = "failed"             # tracking or the endgame could not finish

    @property
    def is_success(self) -> bool:
        return self in (ReturnCode.NONSINGULAR, ReturnCode.SINGULAR)

    @property
    def is_singular(self) -> bool:
        return self is ReturnCode.SINGULAR

    @property
    def is_at_infinity(self) -> bool:
        return self is ReturnCode.AT_INFINITY


@dataclass(frozen=True)
class PathResult:
    """One path of a solve.

    Attributes:
        path_number: index of the start solution (stable across backends and runs).
        return_code: a :class:`ReturnCode`.
        solution: ``(n,)`` complex affine endpoint (NaN when at infinity or failed).
        residual: ``|F(solution)|_∞`` after refinement.
        condition: 2-norm condition number of the Jacobian at the solution.
        winding_number: loops the Cauchy endgame needed to close (1 for regular endpoints).
        steps: predictor-corrector steps taken, endgame included.
        multiplicity: how many paths reached the same solution (set when the results are merged).
    """

    path_number: int
    return_code: ReturnCode
    solution: np.ndarray
    residual: float
    condition: float
    winding_number: int
    steps: int
    multiplicity: int = 1

    @property
    def is_success(self) -> bool:
        return self.return_code.is_success

    @property
    def is_real(self) -> bool:
        return bool(self.is_success and np.all(np.abs(self.solution.imag) <= REAL_TOL * (1 + np.abs(self.solution))))


REAL_TOL = 1e-8  # relative imaginary part below which a refined coordinate counts as real


CODES = list(ReturnCode)       # a return code travels as its index here


def path_columns(results: list[PathResult], n: int) -> dict:
    """Path results as columns of arrays, one row per path (floats exact); ``n`` coordinates."""
    return {"path": np.array([r.path_number for r in results], dtype=np.int64),
            "code": np.array([CODES.index(r.return_code) for r in results], dtype=np.int64),
            "x": np.array([r.solution for r in results], dtype=np.complex128).reshape(len(results), n),
            "residual": np.array([r.residual for r in results], dtype=np.float64),
            "condition": np.array([r.condition for r in results], dtype=np.float64),
            "winding": np.array([r.winding_number for r in results], dtype=np.int64),
            "steps": np.array([r.steps for r in results], dtype=np.int64),
            "multiplicity": np.array([r.multiplicity for r in results], dtype=np.int64)}


def path_results(c: dict) -> list[PathResult]:
    """The inverse of :func:`path_columns` (no columns at all: a batch of no paths)."""
    if "path" not in c:
        return []
    return [PathResult(int(c["path"][i]), CODES[int(c["code"][i])], c["x"][i], float(c["residual"][i]),
                       float(c["condition"][i]), int(c["winding"][i]), int(c["steps"][i]),
                       int(c["multiplicity"][i]))
            for i in range(len(c["path"]))]
