"""Scheduling the marching of curve branches: one task per branch, on any backend."""

from __future__ import annotations

import msgpack
import numpy as np

from aspect_dist.plain import unpack_array
from aspect_dist.solve import SolvePlan
from workers import make_backend
from workers.tasks import encode_march_task, encode_plan

from .solve import on_backend, run_with_retries


def run_march(plan: SolvePlan, Y: np.ndarray, c_from, c_to, *, backend: str = "serial", workers=None,
              scheduler: str | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """March every branch (see :func:`aspect_dist.marching.march`), each as its own task.

    Returns the polylines ``(B, K, n)``, whether each branch was followed and where the others
    stopped, on every process of the run (under MPI rank 0 schedules and shares the result).
    """
    runner = make_backend(backend, workers, scheduler)
    digest, plan_bytes = encode_plan(plan)

    def work():
        tasks = {i: encode_march_task(digest, Y[i:i + 1], c_from[i:i + 1], c_to[i:i + 1]) for i in range(len(Y))}
        done = run_with_retries(runner, tasks, describe=lambda i: f"branch {i}")
        parts = [msgpack.unpackb(done[i]) for i in range(len(Y))]
        return tuple(np.concatenate([unpack_array(p[k]) for p in parts]) for k in ("lines", "ok", "stops"))

    return on_backend(runner, plan_bytes, work)
