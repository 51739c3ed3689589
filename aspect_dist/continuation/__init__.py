"""The continuation engine (the paper's App. D): polynomial systems and their batched evaluation,
homotopies, the predictor and corrector, the path tracker and its endgame, start systems and root
counts (:mod:`.start`), refinement, certification, results, :func:`~.solve.solve`, and the plans
and tasks that executors run (:mod:`.execution`, :mod:`.tasks`).  It imports no other stage."""
