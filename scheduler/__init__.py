"""Turns a solve into path-tracking tasks, runs them on a backend and reduces the results."""

from .solve import BACKENDS, partition, run_solve

__all__ = ["BACKENDS", "partition", "run_solve"]
