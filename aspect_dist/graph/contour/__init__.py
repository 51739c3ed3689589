"""Step 4 of the algorithm: the aspect seen from a viewing direction (Sect. 3.4), one module per
stage of its computation, in order: :mod:`.generator` (the contour generator, traced),
:mod:`.pieces` (cut at its cusps), :mod:`.segments` and :mod:`.separation` (close arcs refined),
:mod:`.crossings` (cut at the image's crossings), :mod:`.visibility` (quantitative invisibility),
:mod:`.topology` (the image's components and holes), :mod:`.key` (the canonical key),
:mod:`.degenerate` (views on an event), :mod:`.aspect` (the assembly, :func:`aspect_at`) and
:mod:`.tasks` (many views on an executor, :func:`aspects_at`).
"""

from .aspect import Aspect, aspect_at, image_basis, unit_view
from .tasks import aspects_at

__all__ = ["Aspect", "aspect_at", "aspects_at", "image_basis", "unit_view"]
