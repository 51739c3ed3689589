"""In-process execution: the library's single-machine fallback."""

from __future__ import annotations

from .base import Backend
from .tasks import install_plan, run_task


class SerialBackend(Backend):
    """Runs each task in this process, one after the other."""

    name = "serial"

    def start(self, plan_bytes: bytes) -> None:
        install_plan(plan_bytes)

    def run(self, tasks):
        for task_id, task in tasks.items():
            try:
                yield task_id, run_task(task)
            except Exception as exc:      # reported to the scheduler, which retries
                yield task_id, exc
