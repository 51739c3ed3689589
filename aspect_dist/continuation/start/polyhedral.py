"""The polyhedral start system of Huber and Sturmfels: one path per root of a sparse system.

``G`` has the supports of the target ``F`` (each with the origin added where roots with zero
coordinates are possible) and random unit complex coefficients, so by Bernstein's theorem it has
exactly as many roots as the mixed volume.  They are found cell by cell
(:mod:`.mixed_cells`): for a mixed cell of inner normal ``α`` the substitution ``x = t^α y``,
divided in equation ``i`` by ``t^{β_i}`` (its cell edge's lifted height), gives

    G_i(y, t) = Σ_{a ∈ A_i} c_a t^{⟨a, α⟩ + ω(a) - β_i} y^a,

whose exponents vanish on the cell's two points and are positive elsewhere: at ``t = 0`` it is
the cell's binomial system (:mod:`.binomial`, ``vol`` roots), at ``t = 1`` it is ``G``.  The
exponents are divided by the smallest positive one (the substitution ``t ↦ t^{1/e_min}``), so
that no term is flat in ``t`` near the start.  All cells' homotopies are one powered homotopy
of the compiled tracker (:class:`.homotopy.Homotopy`: every term of ``G`` has a parameter
``t^e``, and each path carries its cell's exponents), so the paths of all cells share its lanes;
the roots of ``G`` then start the straight line
``(1 - t) γ G + t F`` (:func:`.homotopy.straight_line`) like any other start system.

Roots of ``F`` with zero coordinates: unless every variable is proved non-zero at every root
(setting it to zero leaves an equation that is a non-zero constant), the origin joins every
support (Li–Wang 1996): the roots in ``C^n`` of ``F`` are then limits of the paths from the
generic ``G``, by the coefficient-parameter homotopy theorem (Morgan–Sommese 1989).
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from ..evaluation import CompiledSystem
from ..homotopy import Homotopy
from ..plain import pack_array, unpack_array
from ..tracker import PRESETS, LineSegment, TrackerOptions, TrackStatus, track
from .binomial import BinomialSystem
from .mixed_cells import stable_cells, supports_of, torus_cells


def nonzero_at_roots(system: CompiledSystem) -> np.ndarray:
    """Which variables are non-zero at every root: setting ``x_j = 0`` turns some equation
    into a non-zero constant."""
    n = system.n_variables
    exps = system.exponents[:, :n]
    out = np.zeros(n, dtype=bool)
    for a, b in zip(system.equation_starts[:-1], system.equation_starts[1:]):
        E, c = exps[a:b], system.coefficients[a:b]
        constant = (E == 0).all(axis=1)
        for j in range(n):
            survive = E[:, j] == 0
            if (constant[survive]).all() and abs(c[survive & constant].sum()) > 0:
                out[j] = True
    return out


def polyhedral_data(system: CompiledSystem, rng: np.random.Generator, budget: int | None = None,
                    executor=None) -> dict:
    """The polyhedral start of ``system``, as plain data for a :class:`SolvePlan`: supports,
    generic coefficients, lifting and mixed cells (searched on ``executor`` where given), and
    the counts (``mixed_volume`` or ``stable_mixed_volume``, and ``paths``).

    Raises:
        BudgetExceeded: the mixed cells needed more than ``budget`` units of work.
    """
    supports = supports_of(system)
    torus = bool(nonzero_at_roots(system).all())
    if torus:
        lifting, cells = torus_cells(supports, rng, budget, executor)
        counts = {"mixed_volume": sum(c.volume for c in cells)}
    else:
        supports, lifting, cells, stable = stable_cells(supports, rng, budget, executor)
        counts = {"stable_mixed_volume": stable}
    counts["paths"] = sum(c.volume for c in cells)
    coefficients = [np.exp(2j * np.pi * rng.random(len(s))) for s in supports]
    n = system.n_variables
    starts = np.cumsum([0] + [len(s) for s in supports]).astype(np.int64)
    return {"torus": torus, "counts": counts,
            "points": pack_array(np.vstack(supports).astype(np.int64)), "point_starts": pack_array(starts),
            "coefficients": pack_array(np.concatenate(coefficients)),
            "lifting": pack_array(np.concatenate(lifting).astype(np.float64)),
            "cells": pack_array(np.array([c.edges for c in cells], dtype=np.int64).reshape(len(cells), n, 2)),
            "normals": pack_array(np.array([c.normal for c in cells], dtype=np.float64).reshape(len(cells), n)),
            "volumes": pack_array(np.array([c.volume for c in cells], dtype=np.int64))}


class PolyhedralStart:
    """The start system ``G`` of :func:`polyhedral_data`, with its roots (path numbers run over
    the cells in order, then over each cell's binomial roots).

    Args:
        data: from :func:`polyhedral_data`.
        seed: seeds the patches of the cells' homotopy.
    """

    def __init__(self, data: dict, seed: int):
        points, starts = unpack_array(data["points"]), unpack_array(data["point_starts"])
        self.supports = [points[a:b] for a, b in zip(starts[:-1], starts[1:])]
        self.points, self.equation_starts = points, starts
        coefficients, lifting = unpack_array(data["coefficients"]), unpack_array(data["lifting"])
        self.coefficients = [coefficients[a:b] for a, b in zip(starts[:-1], starts[1:])]
        self.lifting = [lifting[a:b] for a, b in zip(starts[:-1], starts[1:])]
        self.cells = unpack_array(data["cells"])
        self.normals = unpack_array(data["normals"])
        self.volumes = unpack_array(data["volumes"])
        self.seed = seed
        self.n = points.shape[1]
        self.groups = [list(range(self.n))]
        self.offsets = np.concatenate([[0], np.cumsum(self.volumes)]).astype(np.int64)
        self.n_paths = int(self.offsets[-1])
        self._cell_cache: dict = {}

    def compiled(self) -> CompiledSystem:
        """``G`` homogenized over one group (the homogeneous coordinates of the target)."""
        affine = CompiledSystem(self.points, np.concatenate(self.coefficients), self.equation_starts, self.n)
        return affine.homogenize(self.groups)

    @cached_property
    def homotopy(self) -> Homotopy:
        """The cells' homotopies as one powered homotopy: every term of ``G`` times its own
        parameter ``t^e``, each path bringing its cell's exponents (:meth:`_cell`), so that the
        paths of all cells fill the tracker's lanes together."""
        T = len(self.points)
        exps = np.hstack([self.points, np.eye(T, dtype=np.int64)])
        system = CompiledSystem(exps, np.concatenate(self.coefficients), self.equation_starts, self.n)
        return Homotopy(system.homogenize(self.groups), self.n, self.groups, np.zeros(T), np.zeros(T),
                        np.random.default_rng([self.seed, 1]), powered=True)

    def _cell(self, k: int):
        """Cell ``k``'s exponents ``⟨a, α⟩ + ω(a) - β_i`` over the smallest positive one (zero on
        its edges) and its binomial system (built once)."""
        if k not in self._cell_cache:
            alpha = self.normals[k]
            heights = []
            for i, (S, w) in enumerate(zip(self.supports, self.lifting)):
                values = S @ alpha + w
                h = values - values[self.cells[k, i, 0]]
                h[self.cells[k, i]] = 0.0
                heights.append(np.maximum(h, 0.0))
            flat = np.concatenate(heights)
            moving = flat > 0
            exponents = flat / (flat[moving].min() if moving.any() else 1.0)
            V, r = [], []
            for i, (S, c) in enumerate(zip(self.supports, self.coefficients)):
                a, b = self.cells[k, i]
                V.append(S[a] - S[b])
                r.append(-c[b] / c[a])
            self._cell_cache[k] = (exponents, BinomialSystem(np.array(V), np.array(r)))
        return self._cell_cache[k]

    def solutions(self, indices, options: TrackerOptions | None = None) -> np.ndarray:
        """The roots of ``G`` with these path numbers, ``(len, n + 1)`` homogeneous coordinates
        (``h = 1``), each tracked from its cell's binomial root; NaN where a path failed."""
        indices = np.asarray(indices, dtype=np.int64)
        B = len(indices)
        Y0 = np.ones((B, self.n + 1), dtype=np.complex128)
        powers = np.empty((B, len(self.points)))
        cell_of = np.searchsorted(self.offsets, indices, side="right") - 1
        for k in np.unique(cell_of):
            rows = np.flatnonzero(cell_of == k)
            exponents, binomial = self._cell(int(k))
            Y0[rows, :self.n] = binomial.solutions(indices[rows] - self.offsets[k])
            powers[rows] = exponents
        homotopy = self.homotopy
        end = track(homotopy, homotopy.patches.project(Y0), LineSegment(np.zeros(B), np.ones(B)),
                    options or PRESETS["default"], powers=powers)
        X = np.full((B, self.n + 1), np.nan, dtype=np.complex128)
        done = end.status == TrackStatus.DONE
        X[done, :self.n] = end.X[done, :self.n] / end.X[done, self.n:]
        X[done, self.n] = 1.0
        return X
