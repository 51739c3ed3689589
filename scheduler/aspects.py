"""Scheduling the aspects of many views (step 4): one task per view, on any backend."""

from __future__ import annotations

import msgpack
import numpy as np

from aspect_dist.aspects import AspectPlan
from workers import make_backend
from workers.tasks import encode_aspect_task, encode_plan

from .solve import on_backend, run_with_retries


def run_aspects(plan: AspectPlan, views: np.ndarray, *, backend: str = "serial", workers=None,
                scheduler: str | None = None, progress=None) -> tuple[list[dict], int]:
    """The aspects of ``views`` as plain data, in order, on every process of the run, and the
    rank of this process (under MPI; 0 elsewhere).

    ``progress(done, total)`` is called as each view finishes.
    """
    runner = make_backend(backend, workers, scheduler)
    digest, plan_bytes = encode_plan(plan)

    def work():
        tasks = {i: encode_aspect_task(digest, views[i:i + 1]) for i in range(len(views))}
        finished = []

        def done(task_id, outcome):
            finished.append(task_id)
            if progress is not None:
                progress(len(finished), len(tasks))

        results = run_with_retries(runner, tasks, done, describe=lambda i: f"view {views[i].tolist()}")
        return [msgpack.unpackb(results[i])["aspects"][0] for i in range(len(views))]

    return on_backend(runner, plan_bytes, work), runner.rank
