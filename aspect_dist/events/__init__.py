"""Step 1 of the algorithm: the visual event curves as polynomial systems (Sect. 2, App. A and B)
and their tracing onto the surface and the view sphere (Sect. 3.1)."""
