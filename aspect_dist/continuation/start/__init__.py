"""Start systems with known roots: total-degree and multi-homogeneous (Bézout) starts, the
polyhedral start of Huber and Sturmfels from the mixed cells of a random lifting and its binomial
systems, and the root counts that choose among them."""
