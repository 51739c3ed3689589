"""Running a benchmark's measurement in a fresh process (under ``mpiexec -n W+1`` for MPI)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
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
    cmd = [sys.executable, str(Path(script).resolve()), *arguments]
    if backend == "mpi":
        mpiexec = Path(sys.executable).parent / "mpiexec"
        cmd = [str(mpiexec) if mpiexec.exists() else shutil.which("mpiexec"), "-n", str(workers + 1)] + cmd
    env = dict(os.environ, **ONE_THREAD)
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
             for _ in range(copies)]
    out = []
    for proc in procs:
        stdout, stderr = proc.communicate()
        if proc.returncode != 0:
            sys.exit(f"{' '.join(cmd)} failed:\n{stderr}")
        out.append(json.loads(stdout.strip().splitlines()[-1]))
    return out
