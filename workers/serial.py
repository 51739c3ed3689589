"""In-process execution, behind the scheduler (retries, checkpoints, progress)."""

from __future__ import annotations

from collections import deque

from aspect_dist.continuation.tasks import run_task

from .base import Backend, TaskStream, outcome


class SerialStream(TaskStream):
    """Runs each task when its result is asked for, in the order submitted."""

    def __init__(self):
        self._queue: deque = deque()

    def submit(self, task_id, task, plan):
        self._queue.append((task_id, task, plan))

    def next(self):
        task_id, task, plan = self._queue.popleft()
        return task_id, outcome(lambda: run_task(task, plan))

    def close(self):
        self._queue.clear()


class SerialBackend(Backend):
    """Runs each task in this process, one after the other."""

    name = "serial"

    def start(self) -> None:
        """Nothing to acquire."""

    def stream(self) -> SerialStream:
        return SerialStream()
