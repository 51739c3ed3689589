"""aspect-dist: exact aspect graphs of algebraic surfaces by distributed homotopy continuation.

The subpackages are the stages of the algorithm, each importing only itself and those above it
in this list: :mod:`.continuation` (the solver, App. D, with its start systems in
:mod:`.continuation.start` and the plans and tasks executors run), :mod:`.curves` (the curve
tracer, Sect. 3.1 and App. C), :mod:`.surfaces` (implicit, parametric and closed rational
surfaces, App. A and B), :mod:`.events` (step 1: the visual event curves, Sect. 2), :mod:`.graph`
(steps 2-4: occlusion, the view sphere's regions, the aspects, the aspect graph, Sect. 3.2-3.4)
and :mod:`.pictures`.  The solver's names are imported here; the geometry's on first use.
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
from .continuation.examples import example_names, example_system

# The geometry (curve tracing, surfaces, events, aspects, graphs) is imported on first use, so
# that a solve does not pay for what it does not run (networkx, scipy.spatial).
_LAZY = {
    "CurveArc": "curves.curve_graph", "CurveGraph": "curves.curve_graph", "CurveNode": "curves.curve_graph",
    "trace_curve": "curves.trace", "ImplicitSurface": "surfaces.implicit", "SingularSurfaceError": "surfaces.implicit",
    "UnboundedSurfaceError": "surfaces.implicit", "ParametricSurface": "surfaces.parametric",
    "RationalSurface": "surfaces.rational", "example_surface": "surfaces.examples", "surface_names": "surfaces.examples",
    "Aspect": "graph.contour", "aspect_at": "graph.contour", "aspects_at": "graph.contour",
    "AspectGraph": "graph.aspect_graph", "Region": "graph.aspect_graph", "aspect_graph": "graph.aspect_graph",
    "VisualEvent": "events.tracing", "visual_events": "events.tracing",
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
