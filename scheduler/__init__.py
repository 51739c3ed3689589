"""Turns a solve into path-tracking tasks, runs them on a backend and reduces the results."""

from workers import BACKENDS

from .checkpoint import Checkpoint, CheckpointError
from .solve import SolveRun, partition, run_solve

__all__ = ["BACKENDS", "Checkpoint", "CheckpointError", "SolveRun", "partition", "run_solve"]
