"""Turns a solve into path-tracking tasks, runs them on a backend and reduces the results."""

from workers import BACKENDS

from .aspects import run_aspects
from .checkpoint import Checkpoint, CheckpointError
from .march import run_march
from .solve import SolveRun, partition, run_solve, run_with_retries

__all__ = ["BACKENDS", "Checkpoint", "CheckpointError", "SolveRun", "partition", "run_aspects", "run_march", "run_solve",
           "run_with_retries"]
