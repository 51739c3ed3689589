"""Execution backends for path-tracking tasks."""
