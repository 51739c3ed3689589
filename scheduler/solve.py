"""Scheduling a solve: cut the paths into tasks, run them on a backend, retry, checkpoint, reduce.

The result never depends on the backend or the number of workers: every path is tracked from
its own start solution with the same homotopy (rebuilt on each worker from the plan), a path's
arithmetic does not depend on the paths tracked beside it, and results are ordered by path number.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field

import numpy as np

from aspect_dist.errors import SolveError
from aspect_dist.solve import SolvePlan, settle, suspect_paths
from workers import make_backend
from workers.tasks import decode_result, encode_plan, encode_task

from .checkpoint import Checkpoint

MAX_CHUNK = 20000         # paths per task at most (memory)
MIN_CHUNK = 16            # paths per task at least, where there are that many (batch efficiency)
CHUNKS_PER_WORKER = 4     # tasks per worker: load balance, retry and checkpoint granularity
MAX_ATTEMPTS = 3          # a task that fails this many times fails the solve


def partition(path_numbers: np.ndarray, n_workers: int) -> list[np.ndarray]:
    """Split path numbers into contiguous chunks: about ``CHUNKS_PER_WORKER`` per worker, each
    within ``[MIN_CHUNK, MAX_CHUNK]`` paths where possible."""
    n = len(path_numbers)
    if n == 0:
        return []
    count = max(1, min(n_workers * CHUNKS_PER_WORKER, n // MIN_CHUNK), -(-n // MAX_CHUNK))
    return [c for c in np.array_split(np.asarray(path_numbers, dtype=np.int64), count) if c.size]


@dataclass
class SolveRun:
    """What :func:`run_solve` hands back: the path results and how the run went."""

    results: list
    stats: dict = field(default_factory=dict)


def _progress_bar(total: int, initial: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit="path", leave=False,
                disable=not (enabled and sys.stderr.isatty()))


def run_with_retries(backend, tasks: dict[int, bytes], on_done=None, describe=str) -> dict[int, bytes]:
    """Run the tasks, re-running each that fails up to ``MAX_ATTEMPTS`` times; returns their
    results by task id.  ``on_done(task_id, result)`` is called as each one finishes."""
    pending = dict(tasks)
    failures = {i: 0 for i in pending}
    results = {}
    while pending:
        for task_id, outcome in backend.run(dict(pending)):
            if isinstance(outcome, BaseException):
                failures[task_id] += 1
                if failures[task_id] >= MAX_ATTEMPTS:
                    raise SolveError(f"task {task_id} ({describe(task_id)}) failed {MAX_ATTEMPTS} times; "
                                     f"last error: {outcome.__class__.__name__}: {outcome}")
                continue
            if on_done is not None:
                on_done(task_id, outcome)
            results[task_id] = outcome
            del pending[task_id]
    return results


def _run_tasks(backend, digest: str, chunks: list[np.ndarray], preset: str, on_done) -> tuple[list, float]:
    """One path-tracking task per chunk; ``on_done(packed, results)`` for each finished task.
    Returns the path results and the seconds the workers spent tracking."""
    tasks = {i: encode_task(digest, chunk, preset) for i, chunk in enumerate(chunks)}
    decoded = {}

    def done(task_id, outcome):
        decoded[task_id] = decode_result(outcome)
        on_done(*decoded[task_id][:2])

    run_with_retries(backend, tasks, done, lambda i: f"paths {chunks[i][0]}..{chunks[i][-1]}")
    return [r for i in sorted(decoded) for r in decoded[i][1]], sum(d[2] for d in decoded.values())


def on_backend(runner, plan_bytes: bytes, work):
    """Start ``runner`` with the plan, call ``work()`` on the scheduling process, close the
    backend, and hand ``work``'s value — or the error it raised — to every process of the run."""
    outcome = None
    with runner:
        runner.start(plan_bytes)
        if runner.is_root:
            try:
                outcome = work()
            except Exception as exc:      # handed to every process below, then raised there
                outcome = exc
    outcome = runner.share(outcome)
    if isinstance(outcome, Exception):
        raise outcome
    return outcome


def run_solve(plan: SolvePlan, *, backend: str = "serial", workers: int | None = None,
              scheduler: str | None = None, checkpoint=None, progress: bool = False) -> SolveRun:
    """Track every path of ``plan`` on ``backend``; results ordered by path number.

    Under MPI every rank gets the run (rank 0 scheduled it); an error is raised on all ranks.
    """
    started = time.perf_counter()
    runner = make_backend(backend, workers, scheduler)
    digest, plan_bytes = encode_plan(plan)
    store = Checkpoint(checkpoint, digest, plan.n_paths) if checkpoint is not None else None
    try:
        outcome = on_backend(runner, plan_bytes, lambda: _schedule(runner, plan, digest, store, progress, started))
    finally:
        if store:
            store.close()
    outcome.stats["teardown_seconds"] = time.perf_counter() - started - outcome.stats["wall_seconds"]
    outcome.stats["wall_seconds"] += outcome.stats["teardown_seconds"]
    outcome.stats["rank"] = runner.rank
    return outcome


def _schedule(runner, plan: SolvePlan, digest: str, store, progress: bool, started: float) -> SolveRun:
    """The scheduling process's part of :func:`run_solve`."""
    if store:
        store.open()
    ready = time.perf_counter()
    n_paths = plan.n_paths
    done = dict(store.results) if store else {}
    missing = np.array([p for p in range(n_paths) if p not in done], dtype=np.int64)
    with _progress_bar(n_paths, len(done), progress) as bar:
        def record(packed, task_results):
            if store:
                store.add(packed, task_results)
            bar.update(len(task_results))

        tracked, seconds = _run_tasks(runner, digest, partition(missing, runner.n_workers), "default", record)
    results = sorted(list(done.values()) + tracked, key=lambda r: r.path_number)
    suspects = suspect_paths(results)
    redone, extra = _run_tasks(runner, digest, partition(np.array(suspects), runner.n_workers),
                               "conservative", lambda *_: None) if suspects else ([], 0.0)
    results = settle(results, redone)
    finished = time.perf_counter()
    stats = {"backend": runner.name, "workers": runner.n_workers, "paths_tracked": len(missing),
             "paths_resumed": len(done), "paths_retracked": len(suspects), "tracking_seconds": seconds + extra,
             "startup_seconds": ready - started, "run_seconds": finished - ready, "wall_seconds": finished - started}
    return SolveRun(results, stats)
