"""The one function every worker runs, and where it finds a task's kind.

A task names its kind and the module that defines it — tracking the paths of a solve or of a
sweep of parameter homotopies (:data:`aspect_dist.continuation.solve.TRACK`), marching curve
branches (:data:`aspect_dist.curves.marching.MARCH`), the aspects of views
(:data:`aspect_dist.graph.contour.tasks.ASPECT`), pictures of a surface
(:data:`aspect_dist.pictures.render.PICTURE`).  :func:`task_kind` imports that module the first
time a task of the kind runs here, and the kind registers itself (:class:`~.execution.TaskKind`);
adding a kind touches neither this module nor the executors, which only move bytes.

A worker runs :func:`run_task` on a task's payload.  Plans are content-addressed: a task names
its plan by digest, and a worker keeps the plans it has built in a bounded per-process cache.
A task whose plan the worker does not hold, and that did not bring it along, raises
:class:`PlanMissing`; the executor sends it again with the plan.
"""

from __future__ import annotations

import hashlib
import os
import time
from importlib import import_module

import msgpack

from .execution import KINDS, pack_columns
from .plain import unpack_array
from .solve import make_plan, track_paths


def task_kind(name: str, module: str):
    """The :class:`~.execution.TaskKind` called ``name``, defined in ``module``."""
    if name not in KINDS:
        import_module(module)
    return KINDS[name]


MAX_PLANS = 16      # plans kept per worker; the least recently used is dropped first

_PLANS: dict[str, object] = {}


class PlanMissing(Exception):
    """The worker does not hold the task's plan: send the task again with the plan."""


def _plan(digest: str, plan_bytes: bytes | None):
    """The plan named ``digest``, from the cache or built from ``plan_bytes``."""
    plan = _PLANS.pop(digest, None)
    if plan is None:
        if plan_bytes is None:
            raise PlanMissing(f"plan {digest[:12]} is not on worker {os.getpid()}")
        if hashlib.sha256(plan_bytes).hexdigest() != digest:
            raise ValueError(f"plan {digest[:12]}: the bytes sent do not have that digest")
        d = msgpack.unpackb(plan_bytes)
        kind = task_kind(d["kind"], d["module"])
        plan = kind.prepare(kind.plan_type.from_dict(d["plan"]))
        while len(_PLANS) >= MAX_PLANS:
            del _PLANS[next(iter(_PLANS))]
    _PLANS[digest] = plan           # the most recently used plan is dropped last
    return plan


def run_task(task: bytes, plan_bytes: bytes | None = None) -> bytes:
    """Run one task (a :meth:`~aspect_dist.continuation.execution.Batch.task` payload); returns its packed
    result columns and the seconds it took.

    Raises:
        PlanMissing: the plan is not held here and ``plan_bytes`` is None.
    """
    spec = msgpack.unpackb(task)
    plan = _plan(spec["plan"], plan_bytes)
    started = time.perf_counter()
    items = {k: unpack_array(v) for k, v in spec["items"].items()}
    columns = task_kind(spec["kind"], spec["module"]).run(plan, items, spec["options"])
    return msgpack.packb({"columns": pack_columns(columns), "seconds": time.perf_counter() - started})


WARM_UP = ["x^2 + y - 2", "x - y^2"]      # a polyhedral solve: the mixed-cell search and the tracker


def warm_up() -> None:
    """Load the compiled kernels in this process (a fresh worker would otherwise pay for it,
    about half a second, inside its first task): the mixed cells of a small system searched,
    and one of its paths tracked, here."""
    _, plan = make_plan(WARM_UP, start_system="polyhedral")
    track_paths(plan, [0])
