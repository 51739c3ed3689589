"""The aspects of many views as tasks on an executor: one task per view (kind ``"aspect"``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...continuation.execution import Batch, TaskKind, run_on
from ...surfaces.rational import implicit_of
from .aspect import Aspect, aspect_at, unit_view


@dataclass
class AspectPlan:
    """What a worker needs to compute aspects: the surface, opacity and seed (plain data)."""

    surface: dict
    opaque: bool
    seed: int = 0

    def to_dict(self) -> dict:
        return {"surface": self.surface, "opaque": self.opaque, "seed": self.seed}

    @classmethod
    def from_dict(cls, d: dict) -> "AspectPlan":
        return cls(d["surface"], d["opaque"], d["seed"])

    def build(self):
        """The plan with its surface rebuilt (once per worker)."""
        from ...surfaces.implicit import ImplicitSurface

        self._surface = ImplicitSurface.from_dict(self.surface)
        return self

    def run(self, views: np.ndarray) -> list[dict]:
        """The aspects of the views, as plain data (:func:`aspect_to_plain`)."""
        return [aspect_to_plain(aspect_at(self._surface, V, opaque=self.opaque, seed=self.seed)) for V in views]


def aspect_to_plain(a: Aspect) -> dict:
    """An :class:`Aspect` as plain data for transport (arrays packed, floats exact)."""
    from ...continuation.plain import pack_array

    return {"view": pack_array(a.view), "opaque": a.opaque, "cusps": a.cusps, "t_junctions": a.t_junctions,
            "components": a.components, "holes": a.holes, "key": a.key, "basis": pack_array(a.basis),
            "arcs": [pack_array(I) for I in a.arcs], "cusp_points": pack_array(a.cusp_points),
            "junction_points": pack_array(a.junction_points), "on_event": a.on_event,
            "visibility": a.visibility}


def aspect_from_plain(d: dict) -> Aspect:
    """The inverse of :func:`aspect_to_plain`."""
    from ...continuation.plain import unpack_array

    return Aspect(unpack_array(d["view"]), d["opaque"], d["cusps"], d["t_junctions"], d["components"],
                  d["holes"], d["key"], unpack_array(d["basis"]), [unpack_array(I) for I in d["arcs"]],
                  unpack_array(d["cusp_points"]), unpack_array(d["junction_points"]), d.get("on_event"),
                  d.get("visibility"))


def aspect_items(plan: AspectPlan, items: dict, options: dict) -> dict:
    """The task of kind ``"aspect"``: the aspects of the views ``items["views"]``, as plain data."""
    return {"aspects": plan.run(items["views"])}


ASPECT = TaskKind("aspect", AspectPlan, aspect_items, max_items=1, prepare=AspectPlan.build)


def aspects_at(surface, views, *, opaque: bool = True, executor=None, backend: str = "serial", workers=None,
               scheduler: str | None = None, seed: int = 0) -> list[Aspect]:
    """:func:`aspect_at` for many views, each view a task on the executor (see
    :func:`aspect_dist.continuation.solve` for ``executor``, ``backend``, ``workers``, ``scheduler``).

    Raises:
        InvalidInputError: a view is not three finite numbers or has length 0.
    """
    views = np.array([unit_view(V, f"views[{k}]") for k, V in enumerate(views)]).reshape(-1, 3)
    plan = AspectPlan(implicit_of(surface).to_dict(), bool(opaque), int(seed))

    def work(ex):
        plain = ex.gather(Batch(ASPECT, plan, {"views": views}))["aspects"]
        return [aspect_from_plain(d) for d in plain]

    return run_on(work, executor, backend, workers, scheduler)
