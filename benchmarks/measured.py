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
    cmd = [sys.executable, str(Path(script).resolve()), *arguments]
    if backend == "mpi":
        mpiexec = Path(sys.executable).parent / "mpiexec"
        cmd = [str(mpiexec) if mpiexec.exists() else shutil.which("mpiexec"), "-n", str(workers + 1)] + cmd
    proc = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ, **ONE_THREAD))
    if proc.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed:\n{proc.stderr}")
    return json.loads(proc.stdout.strip().splitlines()[-1])
