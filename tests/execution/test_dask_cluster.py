"""Solving through a running dask cluster, and surviving the loss of one of its workers."""

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

import aspect_dist as ad
from aspect_dist.cli import main


def _wait_for_records(path, count, thread=None, timeout=120):
    """Wait until the checkpoint at ``path`` holds ``count`` task records (or the run ended)."""
    from helpers import checkpointed_tasks

    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if checkpointed_tasks(path) >= count:
            return True
        if thread is not None and not thread.is_alive():
            return False
        time.sleep(0.02)
    return False


@pytest.mark.dask
def test_cli_solves_through_a_running_scheduler(dask_cluster, tmp_path, capsys):
    address, scheduler, workers = dask_cluster
    out = tmp_path / "k5.json"
    proc = subprocess.run([sys.executable, "-m", "aspect_dist", "solve", "katsura5", "--backend", "dask",
                           "--scheduler", address, "--json", str(out)], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "on dask (2 workers)" in proc.stdout
    assert json.loads(out.read_text())["summary"]["nonsingular"] == 32
    reference = tmp_path / "k5-serial.json"
    assert main(["solve", "katsura5", "--json", str(reference)]) == 0
    capsys.readouterr()
    assert out.read_text() == reference.read_text()
    assert scheduler.poll() is None and all(w.poll() is None for w in workers)


@pytest.mark.dask
def test_a_worker_killed_in_the_middle_of_a_solve(dask_cluster, tmp_path):
    from distributed import Client

    address, _, _ = dask_cluster
    system = ad.example_system("cyclic6")
    expected = ad.solve(system).to_json()
    checkpoint = tmp_path / "run.ckpt"
    outcome = {}

    def run():
        outcome["result"] = ad.solve(system, backend="dask", scheduler=address, checkpoint=checkpoint)

    solver = threading.Thread(target=run, daemon=True)
    solver.start()
    assert _wait_for_records(checkpoint, 1, solver), "the solve ended before any task was recorded"
    with Client(address, timeout="10s", set_as_default=False) as client:
        pid = next(iter(client.run(os.getpid).values()))
    os.kill(pid, signal.SIGKILL)                      # the nanny restarts it; dask reschedules
    killed_while_running = solver.is_alive()
    solver.join(timeout=300)
    assert killed_while_running and not solver.is_alive()
    result = outcome["result"]
    assert result.to_json() == expected
    assert result.n_nonsingular == 156 and result.n_failed == 0


def test_a_pool_process_killed_in_the_middle_of_a_solve(tmp_path):
    import psutil

    system = ad.example_system("cyclic6")
    expected = ad.solve(system).to_json()
    checkpoint = tmp_path / "run.ckpt"
    outcome = {}
    solver = threading.Thread(target=lambda: outcome.update(
        result=ad.solve(system, backend="processes", workers=2, checkpoint=checkpoint)), daemon=True)
    solver.start()
    assert _wait_for_records(checkpoint, 1, solver), "the solve ended before any task was recorded"
    me = psutil.Process()
    children = [c for c in me.children() if c.cmdline() == me.cmdline()]     # forked: the pool's, not a cluster's
    assert children, "no pool process to kill"
    os.kill(children[0].pid, signal.SIGKILL)          # breaks the pool: its tasks are retried
    killed_while_running = solver.is_alive()
    solver.join(timeout=300)
    assert killed_while_running and outcome["result"].to_json() == expected


class _KillingExecutor:
    """A real dask executor that kills one worker process of the cluster at a chosen moment:
    ``delay`` seconds after batch number ``at_batch`` starts (0: before its tasks are sent)."""

    def __init__(self, executor, address, at_batch: int, delay: float):
        self.inner, self.address, self.at_batch, self.delay = executor, address, at_batch, delay
        self.batches, self.killed = 0, None

    def __getattr__(self, name):
        return getattr(self.inner, name)

    def _kill(self):
        from distributed import Client

        with Client(self.address, timeout="10s", set_as_default=False) as client:
            pid = next(iter(client.run(os.getpid).values()))
        os.kill(pid, signal.SIGKILL)              # the nanny starts a fresh worker, without any plan
        self.killed = pid

    def gather(self, batch):
        from aspect_dist.continuation.execution import concatenate

        return concatenate(list(self.run(batch)), batch.n_items)

    def run(self, batch):
        self.batches += 1
        if self.batches == self.at_batch:
            if self.delay:
                threading.Timer(self.delay, self._kill).start()
            else:
                self._kill()
        return self.inner.run(batch)


@pytest.mark.dask
def test_a_worker_killed_while_the_plan_reaches_the_workers(dask_cluster):
    address, _, _ = dask_cluster
    system = ad.example_system("cyclic6")
    expected = ad.solve(system).to_json()
    with ad.executor("dask", scheduler=address) as ex:
        killer = _KillingExecutor(ex, address, at_batch=1, delay=0.05)   # the first tasks carry the plan
        result = ad.solve(system, executor=killer)
    assert killer.killed and result.to_json() == expected


@pytest.mark.dask
def test_a_worker_killed_between_two_solves_of_a_trace(dask_cluster):
    address, _, _ = dask_cluster
    args = (["(x^2+y^2)^2 - x^2 + y^2"], ["x", "y"], (-2, 2))
    expected = ad.trace_curve(*args).to_json()
    with ad.executor("dask", scheduler=address) as ex:
        killer = _KillingExecutor(ex, address, at_batch=3, delay=0)
        graph = ad.trace_curve(*args, executor=killer)
    assert killer.killed and killer.batches > 3 and graph.to_json() == expected


@pytest.mark.dask
def test_the_scheduler_killed_mid_run_is_one_error_line(tmp_path):
    from helpers import start_cluster, stop

    address, scheduler, (worker,) = start_cluster(1)
    checkpoint = tmp_path / "c7.ckpt"
    try:
        solver = subprocess.Popen([sys.executable, "-m", "aspect_dist", "solve", "cyclic7", "--backend", "dask",
                                   "--scheduler", address, "--checkpoint", str(checkpoint)],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        assert _wait_for_records(checkpoint, 1, timeout=180), "no task finished in time"
        os.kill(scheduler.pid, signal.SIGKILL)
        out, err = solver.communicate(timeout=180)
    finally:
        stop([worker, scheduler])
    assert solver.returncode == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and err.startswith("aspect-dist: error: scheduler:"), err
    assert checkpoint.stat().st_size > 0              # what was done stays


@pytest.mark.dask
def test_a_command_started_with_its_cluster_waits_for_the_first_worker(tmp_path):
    """The scheduler, its worker and the command start together: the command connects before
    the worker has joined, and waits for it rather than finding no workers."""
    from helpers import start_cluster, stop

    address, scheduler, (worker,) = start_cluster(1)
    try:
        proc = subprocess.run([sys.executable, "-m", "aspect_dist", "solve", "noon3", "--backend", "dask",
                               "--scheduler", address, "--json", str(tmp_path / "n3.json")],
                              capture_output=True, text=True, timeout=300)
    finally:
        stop([worker, scheduler])
    assert proc.returncode == 0, proc.stderr
    assert json.loads((tmp_path / "n3.json").read_text())["summary"]["nonsingular"] == 21


@pytest.mark.dask
def test_a_local_cluster_that_does_not_start_fails_the_run_with_one_error(monkeypatch):
    """The local cluster starts in the background; a start that fails is the run's error, a
    SolveError naming the cause, at the first task, and the executor still closes."""
    import workers.dask_backend as dask_backend

    def no_cluster(n_workers):
        raise OSError("no free port")

    monkeypatch.setattr(dask_backend, "local_cluster", no_cluster)
    with pytest.raises(ad.SolveError, match=r"local cluster did not start \(OSError: no free port\)"):
        with ad.executor("dask", workers=1) as ex:
            ad.solve(ad.example_system("noon3"), executor=ex)


@pytest.mark.dask
def test_a_bad_surface_read_while_the_cluster_starts_is_one_error_line(tmp_path, capsys):
    """``graph`` reads its surface while its local cluster starts: a surface that does not
    parse is one error line, and the cluster, waited for, is gone when the command returns."""
    import psutil

    def spawned():
        return {p for p in psutil.Process().children(recursive=True) if "spawn_main" in " ".join(p.cmdline())}

    before = spawned()          # other tests' clusters on this process
    code = main(["graph", "x^2 + y^2 +", "--backend", "dask", "--workers", "1", "--out", str(tmp_path / "g")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith("aspect-dist: error:"), err
    assert not psutil.wait_procs(spawned() - before, timeout=10)[1]


RECIPE = Path(__file__).resolve().parents[2] / "deploy" / "dask" / "precompute.sh"


@pytest.mark.dask
@pytest.mark.slow
def test_the_precompute_recipe_resumes_on_a_cluster_started_again_after_its_scheduler_was_lost(tmp_path):
    """deploy/dask/precompute.sh: the scheduler is killed once a task is checkpointed, and a new
    one started at the same address once the command has failed; the script runs it again, and
    it completes the cubic's parabolic data from the checkpoint (60 points, the closed form)."""
    from helpers import checkpointed_tasks, free_port, start_cluster, stop

    from aspect_dist.events.generic import GenericData

    port = free_port()
    address, scheduler, workers = start_cluster(1, port)
    data = tmp_path / "data"
    checkpoint = data / "generic-3-0.msgpack.parabolic.checkpoint"
    env = dict(os.environ, WAIT="1", ATTEMPTS="10", ASPECT_DIST_VENV=str(Path(sys.executable).parent.parent))
    script = subprocess.Popen(["bash", str(RECIPE), address, "3", "--kinds", "parabolic", "--out", str(data)],
                              env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lines, lost = [], threading.Event()

    def read_errors():
        for line in script.stderr:
            lines.append(line)
            if "the cluster was lost" in line:
                lost.set()

    reader = threading.Thread(target=read_errors, daemon=True)
    reader.start()
    try:
        deadline = time.monotonic() + 180
        while not checkpointed_tasks(checkpoint) and script.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        assert checkpointed_tasks(checkpoint), "no task checkpointed in time"
        os.kill(scheduler.pid, signal.SIGKILL)
        stop(workers)
        assert lost.wait(timeout=180), "".join(lines)
        address, scheduler, workers = start_cluster(1, port)
        out = script.stdout.read()
        script.wait(timeout=300)
        reader.join(timeout=10)
    finally:
        if script.poll() is None:
            script.kill()
        stop([*workers, scheduler])
    err = "".join(lines)
    assert script.returncode == 0, err
    assert "the cluster was lost (attempt 1 of 10)" in err and "resumed from" in err, err
    assert "parabolic: 60 critical points" in out, out
    assert len(GenericData.load(data / "generic-3-0.msgpack").curves["parabolic"].solutions) == 60
