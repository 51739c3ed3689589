"""Scheduling a solve: cut the paths into chunks, track them, re-track suspects, order the results.

The result never depends on how the paths were cut: every path is tracked from its own start
solution with the same homotopy, and results are ordered by path number.
"""

from __future__ import annotations

import sys

import numpy as np

from aspect_dist.errors import InvalidInputError
from aspect_dist.solve import SolvePlan, retrack_suspects, track_paths

BACKENDS = ("serial",)
MAX_CHUNK = 20000   # paths per batch: large enough for the batched tracker, small enough for memory


def partition(n_paths: int, n_chunks: int, max_chunk: int = MAX_CHUNK) -> list[np.ndarray]:
    """Split path numbers ``0..n_paths-1`` into at least ``n_chunks`` contiguous chunks."""
    count = max(n_chunks, -(-n_paths // max_chunk), 1)
    return [c for c in np.array_split(np.arange(n_paths), count) if c.size]


def _progress_bar(total: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, unit="path", disable=not (enabled and sys.stderr.isatty()), leave=False)


def run_solve(plan: SolvePlan, *, backend: str = "serial", workers: int | None = None,
              progress: bool = False) -> list:
    """Track every path of ``plan`` on ``backend``; returns the path results ordered by number."""
    if backend not in BACKENDS:
        raise InvalidInputError(f"backend: expected one of {', '.join(BACKENDS)}, got {backend!r}")
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise InvalidInputError(f"workers: expected a positive integer, got {workers!r}")
    results = []
    with _progress_bar(plan.n_paths, progress) as bar:
        for chunk in partition(plan.n_paths, 1):
            results += track_paths(plan, chunk, on_finished=bar.update)
    return retrack_suspects(plan, results)
