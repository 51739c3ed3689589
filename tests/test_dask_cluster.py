"""Solving through a running dask cluster, and surviving the loss of one of its workers."""

import json
import os
import signal
import subprocess
import sys
import threading
import time

import pytest

import aspect_dist as ad
from aspect_dist.cli import main


def _wait_for_records(path, count, thread=None, timeout=120):
    """Wait until the checkpoint at ``path`` holds ``count`` task records (or the run ended)."""
    from scheduler.checkpoint import MAGIC, _records

    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if path.exists():
            data = path.read_bytes()
            if data.startswith(MAGIC) and sum(1 for _ in _records(data, path)) >= count + 1:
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
    children = psutil.Process().children()
    assert children, "no pool process to kill"
    os.kill(children[0].pid, signal.SIGKILL)          # breaks the pool: its tasks are retried
    killed_while_running = solver.is_alive()
    solver.join(timeout=300)
    assert killed_while_running and outcome["result"].to_json() == expected
