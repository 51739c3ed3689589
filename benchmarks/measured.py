"""Running a benchmark's measurement in a fresh process (under ``mpiexec -n W+1`` for MPI)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ONE_THREAD = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}


def launch(script: str, arguments: list[str], backend: str, workers: int) -> dict:
    """Run ``script arguments`` (which prints its measurement as JSON on its last line) in a
    new process, with one thread per process; the measurement."""
    return launch_together(script, arguments, backend, workers, copies=1)[0]


def launch_together(script: str, arguments: list[str], backend: str, workers: int, copies: int = 2) -> list[dict]:
    """``copies`` runs of :func:`launch`'s at once, side by side; their measurements.  Two
    1-worker runs side by side measure what the machine gives two workers: each slows down by
    what the cores share (memory bandwidth, caches, turbo), and ``2 T_1 / T_pair`` bounds the
    speed-up any scheduler could reach on 2 workers."""
    cmd = on_backend([sys.executable, str(Path(script).resolve()), *arguments], backend, workers)
    return [json.loads(out.strip().splitlines()[-1]) for _, out in side_by_side([cmd] * copies)]


def on_backend(command: list[str], backend: str, workers: int) -> list[str]:
    """``command`` as it runs on ``workers`` workers of ``backend``: under ``mpiexec -n W+1``
    (the root and W worker ranks) for MPI, as it is otherwise."""
    return [mpiexec(), "-n", str(workers + 1), *command] if backend == "mpi" else command


def mpiexec() -> str:
    """``mpiexec`` beside this Python (the ``mpich`` wheel's), else the one on the PATH."""
    beside = Path(sys.executable).parent / "mpiexec"
    return str(beside) if beside.exists() else shutil.which("mpiexec")


def wall_times(commands: list[list[str]]) -> list[float]:
    """The commands started side by side, one thread per process; each one's seconds from its
    start to its exit."""
    return [seconds for seconds, _ in side_by_side(commands)]


def side_by_side(commands: list[list[str]]) -> list[tuple[float, str]]:
    """The commands started at once, one thread per process: each one's seconds from its start
    to its exit, and its standard output.  A command that fails ends the benchmark with its
    error output."""
    env = dict(os.environ, **ONE_THREAD)
    outs = [tempfile.TemporaryFile("w+") for _ in commands]       # files: no pipe to fill and block on
    errs = [tempfile.TemporaryFile("w+") for _ in commands]
    started = time.perf_counter()
    procs = [subprocess.Popen(cmd, stdout=out, stderr=err, text=True, env=env)
             for cmd, out, err in zip(commands, outs, errs)]
    seconds = [0.0] * len(procs)
    waiting = dict(enumerate(procs))
    while waiting:
        for k, proc in list(waiting.items()):
            if proc.poll() is not None:
                seconds[k] = time.perf_counter() - started
                del waiting[k]
                if proc.returncode != 0:
                    errs[k].seek(0)
                    sys.exit(f"{' '.join(commands[k])} failed:\n{errs[k].read()}")
        time.sleep(0.01)
    for out in outs:
        out.seek(0)
    return [(t, out.read()) for t, out in zip(seconds, outs)]
