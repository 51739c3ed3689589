"""Helpers shared by the tests: reference systems, PHCpack solution lists, external tools, processes."""

from __future__ import annotations

import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import sympy

DATA = Path(__file__).parent / "data"


def phc_solutions(name: str) -> np.ndarray:
    """The solutions PHCpack listed after the system in ``tests/data/NAME.phc``, ``(k, n)``."""
    text = (DATA / f"{name}.phc").read_text().split("THE SOLUTIONS")[1]
    blocks = text.split("the solution for t :")[1:]
    rows = []
    for block in blocks:
        coords = re.findall(r"^\s*(\w+)\s*:\s*(\S+)\s+(\S+)\s*$", block.split("==")[0], flags=re.M)
        rows.append({name: complex(float(re_), float(im)) for name, re_, im in coords})
    return rows


def random_dense_system(n: int, degree: int, seed: int) -> list:
    """``n`` dense polynomials of the given degree in ``n`` unknowns with random complex coefficients."""
    rng = np.random.default_rng(seed)
    xs = sympy.symbols(f"x1:{n + 1}")
    monomials = sorted(sympy.itermonomials(xs, degree), key=sympy.default_sort_key)
    eqs = []
    for _ in range(n):
        c = rng.normal(size=len(monomials)) + 1j * rng.normal(size=len(monomials))
        eqs.append(sum(complex(ci) * m for ci, m in zip(c, monomials)))
    return eqs, list(xs)


def random_bilinear_system(seed: int) -> list[str]:
    """Four random equations of bidegree (1, 1) in the groups {x1, x2}, {y1, y2}: 6 roots."""
    rng = np.random.default_rng(seed)
    monomials = ["x1*y1", "x1*y2", "x2*y1", "x2*y2", "x1", "x2", "y1", "y2", "1"]
    return [" + ".join(f"({c:.6f})*{m}" for c, m in zip(rng.normal(size=9), monomials)) for _ in range(4)]


def find_tool(name: str) -> str | None:
    """An executable installed beside this Python (the venv's ``mpiexec``), else on the PATH, else None."""
    beside = Path(sys.executable).parent / name
    return str(beside) if beside.exists() else shutil.which(name)


def tool(name: str) -> str:
    """An executable installed beside this Python (the venv's ``mpiexec``), else on the PATH."""
    return find_tool(name) or name


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def checkpointed_tasks(path: Path) -> int:
    """The task records in the checkpoint at ``path`` so far (0 where it is not written yet)."""
    from scheduler.checkpoint import MAGIC, _records

    data = path.read_bytes() if path.exists() else b""
    return max(0, sum(1 for _ in _records(data, path)) - 1) if data.startswith(MAGIC) else 0


def start_cluster(n_workers: int, port: int | None = None):
    """``dask scheduler`` (on ``port``, else a free one) and ``n_workers`` ``dask worker``
    processes on 127.0.0.1, started and not waited for: ``(address, scheduler process, worker
    processes)``; stop them with :func:`stop`."""
    port = port or free_port()
    address = f"tcp://127.0.0.1:{port}"
    quiet = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    scheduler = subprocess.Popen([sys.executable, "-m", "dask", "scheduler", "--host", "127.0.0.1",
                                  "--port", str(port), "--no-dashboard"], **quiet)
    workers = [subprocess.Popen([sys.executable, "-m", "dask", "worker", address, "--nworkers", "1",
                                 "--nthreads", "1", "--no-dashboard", "--name", f"worker-{i}"], **quiet)
               for i in range(n_workers)]
    return address, scheduler, workers


def stop(processes) -> None:
    """Stop processes by their ids: SIGTERM, then SIGKILL for any still running after 5 s (a
    ``dask worker`` whose nanny restarted its worker in a test can sit on a SIGTERM for 20 s
    and more; these processes hold nothing to keep, and a spawned worker exits with its nanny)."""
    for p in processes:
        if p.poll() is None:
            os.kill(p.pid, signal.SIGTERM)
    deadline = time.monotonic() + 5
    for p in processes:
        try:
            p.wait(timeout=max(0.1, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            os.kill(p.pid, signal.SIGKILL)
            p.wait()


# The built-ins whose tangent crossings the suite reads back instead of tracing them again (the
# costliest trace of their graphs: minutes of both cores); every other event curve of theirs is
# traced.  Written by
#     python -m aspect_dist events NAME --kinds tangent_crossing --backend processes --workers 2 --out DIR
# and DIR/events.json copied to tests/data/events/NAME-tangent-crossings.json; test_events checks
# every point of them against the tangent-crossing conditions on the surface as it is now.  The
# torus's tangent crossings are traced in the suite, against their closed forms.
STORED_TANGENT_CROSSINGS = ("dimpled",)


def events_of(name: str, **where) -> list:
    """The visual events of the built-in ``name`` for a graph: traced on ``where`` (the backend
    and workers of :func:`aspect_dist.events.tracing.visual_events`), its tangent crossings read
    from ``tests/data/events`` where it has them stored."""
    from aspect_dist.events.equations import EVENT_CURVES
    from aspect_dist.events.tracing import load_events, visual_events
    from aspect_dist.surfaces.examples import example_surface

    if name not in STORED_TANGENT_CROSSINGS:
        return visual_events(example_surface(name), **where)
    traced = visual_events(example_surface(name), kinds=[k for k in EVENT_CURVES if k != "tangent_crossing"], **where)
    return traced + load_events(stored_tangent_crossings(name))


def stored_tangent_crossings(name: str) -> Path:
    return DATA / "events" / f"{name}-tangent-crossings.json"


def distance_to_polylines(points, polylines) -> np.ndarray:
    """Distance of each point ``(k, d)`` to the nearest segment of the polylines (arrays of
    ``(m, d)`` vertices), exactly.  A segment within ``r`` of a point has its midpoint within
    ``r`` plus half its length: the short segments (up to 4 times the median length) are found
    by a k-d tree of their midpoints, the few long ones are all measured."""
    from scipy.spatial import cKDTree

    points = np.asarray(points, dtype=float)
    A = np.concatenate([np.asarray(p, dtype=float)[:-1] for p in polylines])
    D = np.concatenate([np.diff(np.asarray(p, dtype=float), axis=0) for p in polylines])
    length = np.linalg.norm(D, axis=1)
    short = length <= 4 * np.median(length)

    def to_segments(p, s):       # distances from the points p to the segments s (one each, or all)
        t = np.clip(np.einsum("...i,...i->...", p - A[s], D[s]) / np.maximum(length[s] ** 2, 1e-300), 0, 1)
        return np.linalg.norm(p - A[s] - t[..., None] * D[s], axis=-1)

    best = np.full(len(points), np.inf)
    for s in np.array_split(np.flatnonzero(~short), max(1, (~short).sum() // 64)):
        if len(s):
            best = np.minimum(best, to_segments(points[:, None, :], s[None]).min(axis=1))
    s = np.flatnonzero(short)
    tree = cKDTree(A[s] + D[s] / 2)
    _, nearest = tree.query(points)
    best = np.minimum(best, to_segments(points, s[nearest]))
    near = tree.query_ball_point(points, best + length[s].max() / 2)
    who = np.repeat(np.arange(len(points)), [len(k) for k in near])
    np.minimum.at(best, who, to_segments(points[who], s[np.concatenate(near).astype(np.int64)]))
    return best
