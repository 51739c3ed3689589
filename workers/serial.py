"""In-process execution, behind the scheduler (retries, checkpoints, progress)."""

from __future__ import annotations

from aspect_dist.continuation.tasks import run_task

from .base import Backend


class SerialBackend(Backend):
    """Runs each task in this process, one after the other."""

    name = "serial"

    def start(self) -> None:
        """Nothing to acquire."""

    def submit(self, tasks):
        for task_id, (task, plan) in tasks.items():
            try:
                yield task_id, run_task(task, plan)
            except Exception as exc:      # reported to the scheduler
                yield task_id, exc
