"""The curve tracer (Sect. 3.1, App. C): the real branches of a curve of n equations in n + 1
unknowns from its critical points, its witness sets and their trace test, slices and marches,
assembled into a :class:`~.curve_graph.CurveGraph`.  It imports only the continuation engine."""
