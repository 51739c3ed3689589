"""dask ``distributed``: a ``LocalCluster`` we start and close, or an existing scheduler."""

from __future__ import annotations

import logging

from aspect_dist.errors import InvalidInputError

from distributed.diagnostics.plugin import WorkerPlugin

from .base import Backend, completed
from .tasks import install_plan, run_task

CONNECT_TIMEOUT = "5s"
PLUGIN = "aspect-dist-plan"


def local_cluster(n_workers: int):
    """A ``LocalCluster`` of single-threaded worker processes on this machine."""
    import dask
    from distributed import LocalCluster

    # the workers' statistical profiler samples the tracking thread every 10 ms: not here
    with dask.config.set({"distributed.worker.profile.enabled": False}):
        return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                            dashboard_address=None, silence_logs=logging.ERROR)


class PlanPlugin(WorkerPlugin):
    """Installs a plan on a dask worker when the worker starts (or when the plugin is registered)."""

    def __init__(self, plan_bytes: bytes):
        self.plan_bytes = plan_bytes

    def setup(self, worker) -> None:
        install_plan(self.plan_bytes)


class DaskBackend(Backend):
    """Tasks run on dask workers; a worker plugin gives every worker the plan once.

    Args:
        n_workers: workers of the ``LocalCluster`` started when no ``address`` is given.
        address: ``tcp://HOST:PORT`` of a running ``dask scheduler``.

    A worker lost in the middle of a task is handled by dask itself (the task is rescheduled
    on another worker); a task that still fails is reported to the scheduler, which retries it.
    """

    name = "dask"

    def __init__(self, n_workers: int | None = None, address: str | None = None):
        self.address = address
        self.n_workers = n_workers or 2
        self._cluster = None
        self._client = None

    def start(self, plan_bytes: bytes) -> None:
        from distributed import Client

        if self.address is None:
            self._cluster = local_cluster(self.n_workers)
            self._client = Client(self._cluster, set_as_default=False)
        else:
            try:
                self._client = Client(self.address, timeout=CONNECT_TIMEOUT, set_as_default=False)
            except (OSError, TimeoutError, ValueError, TypeError) as exc:
                raise InvalidInputError(f"scheduler: cannot connect to {self.address!r} ({exc})") from None
            workers = self._client.scheduler_info()["workers"]
            if not workers:
                self.close()
                raise InvalidInputError(f"scheduler: {self.address!r} has no workers")
            self.n_workers = sum(w.get("nthreads", 1) for w in workers.values())
        # a worker plugin: every worker, and any worker that joins later (a restarted one),
        # receives the plan once and builds it before running tasks
        self._client.register_plugin(PlanPlugin(plan_bytes), name=PLUGIN)

    def run(self, tasks):
        from distributed import as_completed

        futures = {self._client.submit(run_task, task, pure=False): task_id
                   for task_id, task in tasks.items()}
        return completed(futures, lambda fs: as_completed(fs, loop=self._client.loop))

    def close(self) -> None:
        if self._client is not None:
            if self._cluster is None and self._client.status == "running":
                try:                  # leave a shared cluster as we found it
                    self._client.unregister_worker_plugin(PLUGIN)
                except (ValueError, KeyError, OSError):
                    pass
            self._client.close()
            self._client = None
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None
