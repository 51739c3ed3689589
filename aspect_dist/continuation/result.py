"""Merging path results into distinct solutions, and the :class:`SolveResult` of a solve."""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .path_result import PathResult, ReturnCode

NONSINGULAR_TOL = 1e-8   # relative distance under which two refined regular endpoints may be one root,
ACCURACY = 1e3 * np.finfo(float).eps   # ... if it is also within their accuracy, ACCURACY * condition
SINGULAR_TOL = 1e-5      # relative distance under which singular endpoints (Cauchy estimates) are one root


@dataclass(frozen=True)
class Solution:
    """A distinct finite solution: where it is, what kind, and which paths reached it."""

    x: np.ndarray
    kind: ReturnCode
    multiplicity: int
    real: bool
    residual: float
    condition: float
    paths: tuple[int, ...]

    def to_dict(self) -> dict:
        """JSON-ready; a non-finite residual or condition number (exactly singular) is ``null``."""
        def number(v: float):
            return float(v) if np.isfinite(v) else None

        return {"x": [[float(z.real), float(z.imag)] for z in self.x], "kind": self.kind.value,
                "multiplicity": self.multiplicity, "real": self.real, "residual": number(self.residual),
                "condition": number(self.condition), "paths": list(self.paths)}


def clusters(points: np.ndarray, tol) -> list[list[int]]:
    """Group rows of ``points (k, n)`` whose relative distance ``|a - b|_∞ / (1 + |a|_∞)`` is below
    ``tol`` (a number, or one per point: a pair uses the larger), transitively.  Each group is
    sorted; groups are ordered by their first member."""
    from scipy.spatial import cKDTree   # imported here: it costs a third of a second at start-up

    k = len(points)
    if k == 0:
        return []
    real = np.concatenate([points.real, points.imag], axis=1)
    scale = 1.0 + np.abs(points).max(axis=1)
    tols = np.broadcast_to(np.asarray(tol, dtype=float), (k,))
    parent = list(range(k))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    tree = cKDTree(real)
    for a, b in tree.query_pairs(r=float((tols * scale).max()) * np.sqrt(real.shape[1]) * 2):
        if np.abs(points[a] - points[b]).max() < max(tols[a], tols[b]) * min(scale[a], scale[b]):
            ra, rb = find(a), find(b)
            if ra != rb:
                parent[max(ra, rb)] = min(ra, rb)
    groups: dict[int, list[int]] = {}
    for i in range(k):
        groups.setdefault(find(i), []).append(i)
    return sorted(groups.values(), key=lambda g: g[0])


def merge(path_results: Sequence[PathResult]) -> tuple[list[Solution], list[int]]:
    """Distinct solutions, and the path numbers of regular endpoints reached more than once.

    Two regular endpoints are one root only when they are closer than their accuracy (about
    ``ACCURACY`` times their condition number, at most ``NONSINGULAR_TOL``), so that two distinct,
    close, ill-conditioned roots are never merged.  A regular root is reached by exactly one path;
    a second path ending there has jumped: those extra paths are returned (the caller re-tracks
    them) and the root is reported once.
    """
    solutions, duplicates = [], []
    for kind in (ReturnCode.NONSINGULAR, ReturnCode.SINGULAR):
        members = [r for r in path_results if r.return_code is kind]
        if not members:
            continue
        points = np.array([r.solution for r in members])
        if kind is ReturnCode.NONSINGULAR:   # distinct roots closer than this are ill-conditioned
            tol = np.minimum(NONSINGULAR_TOL, np.maximum(ACCURACY, ACCURACY * np.array([r.condition for r in members])))
        else:
            tol = SINGULAR_TOL
        for group in clusters(points, tol):
            rs = [members[i] for i in group]
            best = min(rs, key=lambda r: r.residual)
            if kind is ReturnCode.NONSINGULAR:
                duplicates += [r.path_number for r in rs if r is not best]
                multiplicity = 1
            else:
                multiplicity = len(rs)
            solutions.append(Solution(best.solution, kind, multiplicity, best.is_real, best.residual,
                                      best.condition, tuple(sorted(r.path_number for r in rs))))
    solutions.sort(key=lambda s: s.paths[0])
    return solutions, sorted(duplicates)


class SolveResult:
    """All paths of a solve and the distinct solutions they reached.

    Counts follow the JSON contract: ``nonsingular``, ``singular`` and ``real`` count distinct
    finite solutions; ``at_infinity`` and ``failed`` count paths.
    """

    def __init__(self, variables: Sequence[str], path_results: Sequence[PathResult], seed: int,
                 start_system: str, root_counts: dict | None = None):
        self.variables = list(variables)
        self.seed = seed
        self.start_system = start_system
        # the root counts computed to choose the start: total_degree, multihomogeneous,
        # mixed_volume, stable_mixed_volume (those computed)
        self.root_counts = root_counts
        self.path_results = sorted(path_results, key=lambda r: r.path_number)
        self.distinct, _ = merge(self.path_results)
        self.stats: dict = {}   # how the run went (backend, workers, timings); not part of the JSON

    # -- solutions -----------------------------------------------------------------------------
    def solutions(self, only_nonsingular: bool = False) -> np.ndarray:
        """Distinct finite solutions as a ``(k, n)`` complex array."""
        chosen = [s.x for s in self.distinct if s.kind is ReturnCode.NONSINGULAR or not only_nonsingular]
        return np.array(chosen, dtype=np.complex128).reshape(len(chosen), len(self.variables))

    def real_solutions(self, only_nonsingular: bool = False) -> np.ndarray:
        """Distinct real solutions (imaginary parts dropped) as a ``(k, n)`` float array."""
        chosen = [s.x.real for s in self.distinct if s.real
                  and (s.kind is ReturnCode.NONSINGULAR or not only_nonsingular)]
        return np.array(chosen, dtype=np.float64).reshape(len(chosen), len(self.variables))

    # -- counts --------------------------------------------------------------------------------
    @property
    def n_paths(self) -> int:
        return len(self.path_results)

    def _count(self, kind) -> int:
        return sum(1 for s in self.distinct if s.kind is kind)

    @property
    def n_nonsingular(self) -> int:
        return self._count(ReturnCode.NONSINGULAR)

    @property
    def n_singular(self) -> int:
        return self._count(ReturnCode.SINGULAR)

    @property
    def n_real(self) -> int:
        return sum(1 for s in self.distinct if s.real)

    @property
    def n_at_infinity(self) -> int:
        return sum(1 for r in self.path_results if r.return_code.is_at_infinity)

    @property
    def n_failed(self) -> int:
        return sum(1 for r in self.path_results if r.return_code is ReturnCode.FAILED)

    @property
    def n_steps(self) -> int:
        return sum(r.steps for r in self.path_results)

    def summary(self) -> dict:
        return {"paths": self.n_paths, "nonsingular": self.n_nonsingular, "singular": self.n_singular,
                "at_infinity": self.n_at_infinity, "failed": self.n_failed, "real": self.n_real}

    def to_dict(self) -> dict:
        """The JSON document of ``aspect-dist solve --json`` (see the contract in the design)."""
        return {"variables": self.variables, "summary": self.summary(),
                "solutions": [s.to_dict() for s in self.distinct],
                "seed": self.seed, "start_system": self.start_system,
                **({} if self.root_counts is None else {"root_counts": self.root_counts})}

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=1, allow_nan=False)

    def __repr__(self) -> str:
        s = self.summary()
        return (f"SolveResult({s['paths']} paths: {s['nonsingular']} nonsingular, {s['singular']} singular, "
                f"{s['real']} real, {s['at_infinity']} at infinity, {s['failed']} failed)")
