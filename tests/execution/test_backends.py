"""The same solve on every backend, and on any number of workers, gives the same JSON, byte for byte."""

import json
import os
import subprocess
import sys

import pytest

import aspect_dist as ad
from aspect_dist.cli import main

from helpers import random_dense_system, tool

SYSTEMS = ["cyclic5", "katsura5", "dense"]


@pytest.fixture(scope="module")
def system_files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("systems")
    files = {}
    for name in ("cyclic5", "katsura5"):
        files[name] = folder / f"{name}.phc"
        files[name].write_text(ad.write_phc(ad.example_system(name)))
    eqs, xs = random_dense_system(3, 3, seed=5)
    files["dense"] = folder / "dense.phc"
    files["dense"].write_text(ad.write_phc(ad.PolynomialSystem(eqs, variables=xs)))
    return files


def _solve_in_process(capsys, path, out, *options):
    assert main(["solve", str(path), "--json", str(out), *options]) == 0
    capsys.readouterr()
    return out.read_text()


def _solve_under_mpiexec(path, out, workers):
    cmd = [tool("mpiexec"), "-n", str(workers + 1), sys.executable, "-m", "aspect_dist", "solve", str(path),
           "--backend", "mpi", "--json", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.count(" start) in ") == 1      # only rank 0 reports
    return out.read_text()


# every backend on 2 workers for every system; on 1 and 3 workers for the first system
RUNS = [(b, w, s) for b in ("serial", "processes", "dask", "mpi") for w in ((1,) if b == "serial" else (1, 2, 3))
        for s in (SYSTEMS if w == 2 or b == "serial" else SYSTEMS[:1])]
MARKS = {"dask": pytest.mark.dask, "mpi": pytest.mark.mpi}


def _run_id(run):
    backend, workers, system = run
    return f"{backend}-{workers}-{system}"


@pytest.fixture(scope="module")
def serial_reference(system_files, tmp_path_factory):
    folder = tmp_path_factory.mktemp("reference")
    docs = {}
    for name, path in system_files.items():
        ad.solve(ad.read_phc(path))                    # warm up
        out = folder / f"{name}.json"
        assert main(["solve", str(path), "--json", str(out)]) == 0
        docs[name] = out.read_text()
    return docs


@pytest.mark.parametrize("run", [pytest.param(r, marks=[MARKS[r[0]]] if r[0] in MARKS else [], id=_run_id(r))
                                 for r in RUNS])
def test_identical_json_on_every_backend_and_worker_count(run, system_files, serial_reference, tmp_path, capsys):
    backend, workers, system = run
    out = tmp_path / f"{_run_id(run)}.json"
    if backend == "mpi":
        text = _solve_under_mpiexec(system_files[system], out, workers)
    else:
        options = ["--backend", backend] + ([] if backend == "serial" else ["--workers", str(workers)])
        text = _solve_in_process(capsys, system_files[system], out, *options)
    assert text == serial_reference[system]
    summary = json.loads(text)["summary"]
    assert summary["failed"] == 0 and summary["nonsingular"] == {"cyclic5": 70, "katsura5": 32, "dense": 27}[system]


def _worker_settings():
    """What a dask worker runs with: its profiler, event-loop tick, memory monitor, BLAS threads."""
    import dask
    from threadpoolctl import threadpool_info

    get = dask.config.get
    blas = {pool["num_threads"] for pool in threadpool_info() if pool["user_api"] == "blas"} or {1}
    return (get("distributed.worker.profile.enabled"), get("distributed.admin.tick.interval"),
            get("distributed.worker.memory.monitor-interval"), max(blas))


@pytest.mark.dask
def test_identical_json_on_a_dask_cluster_of_more_workers_than_cores():
    """Twice as many single-threaded workers as the machine has cores: the tasks, and the
    mixed-cell search, are cut for all of them, and the result is the serial one.  The workers
    run with the cluster's clocks slowed down and one BLAS thread."""
    workers = 2 * (os.cpu_count() or 1)
    expected = ad.solve(ad.example_system("cyclic6")).to_json()
    with ad.executor("dask", workers=workers) as ex:
        assert ex.n_workers == workers
        settings = ex.backend.client.run(_worker_settings)
        assert len(settings) == workers
        assert set(settings.values()) == {(False, "1s", "1s", 1)}
        result = ad.solve(ad.example_system("cyclic6"), executor=ex)
        assert ex.batches == 2 and ex.tasks > workers       # the mixed cells' subtrees, then the paths
    assert result.stats["workers"] == workers
    assert result.to_json() == expected


def test_library_call_reports_the_run(capsys):
    r = ad.solve(ad.example_system("noon3"), backend="processes", workers=2)
    assert r.n_nonsingular == 21
    assert r.stats["backend"] == "processes" and r.stats["workers"] == 2
    assert r.stats["paths_tracked"] == 21 and r.stats["paths_resumed"] == 0     # its mixed volume


def test_a_plan_too_large_to_travel_with_every_task_reaches_every_worker(monkeypatch):
    import scheduler.executor as scheduled

    monkeypatch.setattr(scheduled, "INLINE_PLAN_BYTES", 0)     # every plan is "large"
    monkeypatch.setattr(scheduled, "FIRST_WAVE", 0)            # and no task carries it at first
    seed = 9173                  # a plan no process has built (forked workers inherit the parent's)
    expected = ad.solve(ad.example_system("cyclic5"), seed=seed).to_json()
    with ad.executor("processes", workers=2) as ex:
        assert ad.solve(ad.example_system("cyclic5"), executor=ex, seed=seed).to_json() == expected
        again = ad.solve(ad.example_system("cyclic5"), executor=ex, seed=seed)    # the workers hold it now
    assert ex.plans_resent >= 1 and again.to_json() == expected


def test_an_executor_that_is_not_one_is_refused():
    with pytest.raises(ad.InvalidInputError, match="executor: expected an executor"):
        ad.solve(["x^2 - 1"], executor="processes")
    with pytest.raises(ad.InvalidInputError, match="not both"):
        with ad.executor("serial") as ex:
            ad.solve(["x^2 - 1"], executor=ex, backend="processes")


def test_a_process_pool_forks_its_workers_when_it_starts():
    """Forked later, by the first task a run's thread sends, a worker could copy a lock that
    another thread holds (numba's, mid-compile) and wait on it for ever."""
    from workers.processes import ProcessBackend

    backend = ProcessBackend(2)
    backend.start()
    try:
        assert len(backend.pool._processes) == 2
    finally:
        backend.close()
