"""aspect-dist: exact aspect graphs of algebraic surfaces by distributed homotopy continuation.

The modules, in dependency order, read as the continuation engine (the paper's App. D):
errors → polynomial systems → batched evaluation → start systems → homotopies → predictor,
corrector → tracker → endgame → refinement → results → solve (each solve a batch of tasks for an
executor, :mod:`.execution`; the task kinds in :mod:`.tasks`); then curve tracing (App. C);
then the surfaces, their visual event systems (App. A, B) and step 1 of the algorithm (Sect. 3.1);
then occlusion (Sect. 3.2), the view sphere's regions (Sect. 3.3), the aspects (Sect. 3.4) and the
aspect graph that assembles them; last the pictures: shaded ray casts (:mod:`.render`), maps of
the view sphere (:mod:`.view_maps`), the figures and the interactive viewer page.
"""

from .errors import AspectDistError, InvalidInputError, SolveError, SystemFormatError
from .continuation.execution import Executor, InProcessExecutor, executor
from .continuation.polynomial import PolynomialSystem
from .continuation.evaluation import CompiledSystem
from .continuation.phc import parse_phc, read_phc, write_phc
from .continuation.start.bezout import MultiHomogeneousStart, TotalDegreeStart
from .continuation.homotopy import Homotopy, parameter_homotopy, straight_line
from .continuation.tracker import PRESETS, TrackerOptions
from .continuation.endgame import EndgameOptions
from .continuation.path_result import PathResult, ReturnCode
from .continuation.result import Solution, SolveResult
from .continuation.solve import solve
from .continuation.start.mixed_cells import mixed_volume
from .surfaces.examples import example_names, example_system
from .events.tracing import VisualEvent, visual_events     # eager: the function shares its module's name

# The geometry (curve tracing, surfaces, events, aspects, graphs) is imported on first use, so
# that a solve does not pay for what it does not run (networkx, scipy.spatial).
_LAZY = {
    "CurveArc": "curves.curve_graph", "CurveGraph": "curves.curve_graph", "CurveNode": "curves.curve_graph",
    "trace_curve": "curves.tracer", "ImplicitSurface": "surfaces.implicit", "SingularSurfaceError": "surfaces.implicit",
    "UnboundedSurfaceError": "surfaces.implicit", "ParametricSurface": "surfaces.parametric",
    "RationalSurface": "surfaces.rational", "example_surface": "surfaces.examples", "surface_names": "surfaces.examples",
    "Aspect": "graph.aspects", "aspect_at": "graph.aspects", "aspects_at": "graph.aspects",
    "AspectGraph": "graph.aspect_graph", "Region": "graph.aspect_graph", "aspect_graph": "graph.aspect_graph",
    "Renderer": "pictures.render", "write_viewer": "pictures.viewer",
}


def __getattr__(name: str):
    if name in _LAZY:
        from importlib import import_module

        value = getattr(import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

__version__ = "0.1.0"

__all__ = [
    "AspectDistError", "InvalidInputError", "SolveError", "SystemFormatError", "Executor", "InProcessExecutor",
    "executor",
    "PolynomialSystem", "CompiledSystem", "parse_phc", "read_phc", "write_phc",
    "TotalDegreeStart", "MultiHomogeneousStart", "Homotopy", "straight_line", "parameter_homotopy",
    "TrackerOptions", "PRESETS", "EndgameOptions", "PathResult", "ReturnCode", "Solution", "SolveResult",
    "solve", "mixed_volume", "example_names", "example_system", "trace_curve", "CurveGraph", "CurveNode", "CurveArc",
    "ImplicitSurface", "ParametricSurface", "RationalSurface", "SingularSurfaceError", "UnboundedSurfaceError", "VisualEvent",
    "visual_events", "example_surface", "surface_names", "Aspect", "aspect_at", "aspects_at", "AspectGraph",
    "Region", "aspect_graph", "Renderer", "write_viewer",
]
