"""The tasks every backend runs: track one chunk of the paths of a solve, march curve branches,
or compute the aspects of views.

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

from aspect_dist.aspects import AspectPlan
from aspect_dist.path_result import PathResult, ReturnCode
from aspect_dist.marching import march
from aspect_dist.plain import pack_array, unpack_array
from aspect_dist.solve import SolvePlan, track_paths
from aspect_dist.tracker import PRESETS

_PLANS: dict[str, SolvePlan | AspectPlan] = {}
MAX_PLANS = 16   # plans kept per worker: a long-lived worker serving many solves drops the least recently used


def encode_plan(plan: SolvePlan | AspectPlan) -> tuple[str, bytes]:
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
        d = msgpack.unpackb(plan_bytes)
        if d.get("kind") == "aspects":
            plan = AspectPlan.from_dict(d).build()
        else:
            plan = SolvePlan.from_dict(d)
            if plan.n_paths:
                track_paths(plan, [0])
        solves = [k for k, p in _PLANS.items() if isinstance(p, SolvePlan)]
        if len(solves) >= MAX_PLANS:        # an aspect plan stays: its tasks run solves of their own
            del _PLANS[solves[0]]
        _PLANS[digest] = plan
    return digest


def encode_task(digest: str, path_numbers: np.ndarray, preset: str = "default") -> bytes:
    return msgpack.packb({"plan": digest, "paths": pack_array(np.asarray(path_numbers, dtype=np.int64)),
                          "preset": preset})


def encode_march_task(digest: str, Y: np.ndarray, c_from: np.ndarray, c_to: np.ndarray) -> bytes:
    return msgpack.packb({"plan": digest, "kind": "march", "Y": pack_array(np.asarray(Y, dtype=np.float64)),
                          "from": pack_array(np.asarray(c_from, dtype=np.float64)),
                          "to": pack_array(np.asarray(c_to, dtype=np.float64))})


def encode_aspect_task(digest: str, views: np.ndarray) -> bytes:
    return msgpack.packb({"plan": digest, "kind": "aspect", "views": pack_array(np.asarray(views, dtype=np.float64))})


def run_task(task: bytes) -> bytes:
    """Run a task with its installed plan: track a chunk of paths, march curve branches, or
    compute the aspects of views."""
    spec = msgpack.unpackb(task)
    plan = _PLANS.pop(spec["plan"], None)
    if plan is None:
        raise RuntimeError(f"plan {spec['plan'][:12]} is not installed on worker {os.getpid()}")
    _PLANS[spec["plan"]] = plan     # the most recently used plan is dropped last
    started = time.perf_counter()
    if spec.get("kind") == "aspect":
        return msgpack.packb({"aspects": plan.run(unpack_array(spec["views"])),
                              "seconds": time.perf_counter() - started})
    if spec.get("kind") == "march":
        lines, ok, stops = march(plan, unpack_array(spec["Y"]), unpack_array(spec["from"]), unpack_array(spec["to"]))
        return msgpack.packb({"lines": pack_array(lines), "ok": pack_array(ok), "stops": pack_array(stops),
                              "seconds": time.perf_counter() - started})
    options = None if spec["preset"] == "default" else PRESETS[spec["preset"]]
    results = track_paths(plan, unpack_array(spec["paths"]), options)
    return msgpack.packb({"results": pack_results(results), "seconds": time.perf_counter() - started})


def pack_results(results: list[PathResult]) -> dict:
    """Path results as columns of packed arrays (compact; floats exact)."""
    def column(values, dtype):
        return pack_array(np.array(values, dtype=dtype))

    return {"path": column([r.path_number for r in results], np.int64),
            "code": [r.return_code.value for r in results],
            "x": pack_array(np.array([r.solution for r in results], dtype=np.complex128)),
            "residual": column([r.residual for r in results], np.float64),
            "condition": column([r.condition for r in results], np.float64),
            "winding": column([r.winding_number for r in results], np.int64),
            "steps": column([r.steps for r in results], np.int64),
            "multiplicity": column([r.multiplicity for r in results], np.int64)}


def unpack_results(d: dict) -> list[PathResult]:
    """The inverse of :func:`pack_results`."""
    cols = {k: unpack_array(v) for k, v in d.items() if k != "code"}
    return [PathResult(int(cols["path"][i]), ReturnCode(code), cols["x"][i], float(cols["residual"][i]),
                       float(cols["condition"][i]), int(cols["winding"][i]), int(cols["steps"][i]),
                       int(cols["multiplicity"][i]))
            for i, code in enumerate(d["code"])]


def decode_result(data: bytes) -> tuple[dict, list[PathResult], float]:
    """``(packed results, path results, seconds spent tracking)`` of a finished task."""
    d = msgpack.unpackb(data)
    return d["results"], unpack_results(d["results"]), float(d["seconds"])
