"""Steps 2 to 4 of the algorithm and the aspect graph: occlusion by ray tracing (Sect. 3.2), the
regions of the view sphere (Sect. 3.3, :mod:`.sphere`), the aspect of each region (Sect. 3.4),
and the graph that assembles them."""
