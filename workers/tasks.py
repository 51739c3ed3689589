"""The task every backend runs: track one chunk of the paths of a solve.

Payloads and results are msgpack bytes of plain data (:mod:`aspect_dist.plain`).  A worker
keeps the plans it has seen in a per-process cache keyed by their digest, so the compiled
system and the homotopy are built once per worker, not once per task; backends put the plan
on each worker once (an initializer, or data scattered to every worker).
"""

from __future__ import annotations

import hashlib
import os
import time

import msgpack
import numpy as np

from aspect_dist.path_result import PathResult
from aspect_dist.plain import pack_array, unpack_array
from aspect_dist.solve import SolvePlan, track_paths
from aspect_dist.tracker import PRESETS

_PLANS: dict[str, SolvePlan] = {}


def encode_plan(plan: SolvePlan) -> tuple[str, bytes]:
    """``(digest, bytes)`` of a plan: the digest names the plan on workers and in checkpoints."""
    data = msgpack.packb(plan.to_dict())
    return hashlib.sha256(data).hexdigest(), data


def install_plan(plan_bytes: bytes) -> str:
    """Decode and build a plan in this process unless it is already there; returns its digest.

    Tracking one path right away loads every compiled kernel the tasks will use, so that this
    cost falls on starting the worker rather than on its first task.
    """
    digest = hashlib.sha256(plan_bytes).hexdigest()
    if digest not in _PLANS:
        plan = SolvePlan.from_dict(msgpack.unpackb(plan_bytes))
        if plan.n_paths:
            track_paths(plan, [0])
        _PLANS[digest] = plan
    return digest


def encode_task(digest: str, path_numbers: np.ndarray, preset: str = "default") -> bytes:
    return msgpack.packb({"plan": digest, "paths": pack_array(np.asarray(path_numbers, dtype=np.int64)),
                          "preset": preset})


def run_task(task: bytes, plan_bytes: bytes | None = None) -> bytes:
    """Track the task's paths with the installed plan (installing ``plan_bytes`` if given)."""
    spec = msgpack.unpackb(task)
    if plan_bytes is not None:
        install_plan(plan_bytes)
    plan = _PLANS.get(spec["plan"])
    if plan is None:
        raise RuntimeError(f"plan {spec['plan'][:12]} is not installed on worker {os.getpid()}")
    paths = unpack_array(spec["paths"])
    started = time.perf_counter()
    options = None if spec["preset"] == "default" else PRESETS[spec["preset"]]
    results = track_paths(plan, paths, options)
    return msgpack.packb({"paths": pack_array(paths), "results": [r.to_dict() for r in results],
                          "seconds": time.perf_counter() - started, "worker": os.getpid()})


def decode_result(data: bytes) -> tuple[np.ndarray, list[PathResult], float]:
    """``(path numbers, path results, seconds spent tracking)`` of a finished task."""
    d = msgpack.unpackb(data)
    return unpack_array(d["paths"]), [PathResult.from_dict(r) for r in d["results"]], float(d["seconds"])
