"""aspect-dist against PHCpack (``phc -b``) on the reference systems, side by side, one core each.

Each solve runs in its own process, so wall time and peak memory (max RSS) are those of a user
running the command: ``python -m aspect_dist solve NAME --json OUT`` (the automatic start
system: polyhedral where the mixed volume is the smallest count) against ``phc -b IN OUT``, and
against the same command with the previous default, ``--start-system total_degree``.  The
mixed-cell and tracking seconds are those the command reports.  Each system runs ``--repeat``
times, aspect-dist and PHCpack one after the other each time (paired runs: both see the same
state of the machine), and the medians are shown.  PHCpack is optional: without ``phc`` on the
PATH its columns stay empty.

    python benchmarks/bench_solve.py [cyclic6 cyclic7 katsura7 katsura8] [--seed S] [--repeat 3]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

DEFAULT = ["cyclic6", "cyclic7", "katsura7", "katsura8"]
ONE_CORE = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
            "MKL_NUM_THREADS": "1"}


def run_timed(cmd: list[str], env=None) -> tuple[float, int, str]:
    """Wall seconds, peak RSS in MiB and output (stdout and stderr) of one child process."""
    started = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env, text=True)
    out = proc.stdout.read()
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - started
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"{' '.join(cmd)} failed: {out}")
    return wall, usage.ru_maxrss // 1024, out


def reported_seconds(stdout: str) -> tuple[float, float]:
    """The mixed-cell and tracking seconds of ``aspect-dist solve``'s summary line."""
    cells = re.search(r"([\d.]+) s of them for mixed cells", stdout)
    tracking = re.search(r"([\d.]+) s tracking", stdout)
    return (float(cells.group(1)) if cells else 0.0), (float(tracking.group(1)) if tracking else 0.0)


def phc_root_count(output: Path) -> int | None:
    """Finite solutions in a ``phc -b`` output file: its regular and singular solution counts,
    summed over the stages it reports them in (the blackbox solves some systems in pieces)."""
    text = output.read_text(errors="replace")
    counts = re.findall(r"number of (?:regular|singular) solutions\s*:\s*(\d+)", text, re.I)
    return sum(map(int, counts)) if counts else None


def _paired_run(name: str, seed: int, tmp: Path, env: dict, phc: str | None) -> dict:
    """One run of aspect-dist (automatic start, then total degree) and of ``phc -b`` on ``name``."""
    from aspect_dist import example_system, write_phc

    out = tmp / f"{name}.json"
    command = [sys.executable, "-m", "aspect_dist", "solve", name, "--seed", str(seed), "--json", str(out)]
    wall, rss, stdout = run_timed(command, env)
    doc = json.loads(out.read_text())
    s = doc["summary"]
    cells, tracking = reported_seconds(stdout)
    row = {"system": name, "start": doc["start_system"], "paths": s["paths"],
           "roots": s["nonsingular"] + s["singular"], "failed": s["failed"], "cells": cells,
           "tracking": tracking, "time": wall, "rss": rss}
    old = tmp / f"{name}-td.json"
    row["td_time"], _, _ = run_timed(command[:-2] + ["--start-system", "total_degree", "--json", str(old)], env)
    row["td_paths"] = json.loads(old.read_text())["summary"]["paths"]
    if phc:
        src, dst = tmp / f"{name}.phc", tmp / f"{name}.out"
        src.write_text(write_phc(example_system(name)))
        row["phc_time"], _, _ = run_timed([phc, "-b", str(src), str(dst)], env)
        row["phc_roots"] = phc_root_count(dst)
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("systems", nargs="*", default=DEFAULT)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeat", type=int, default=3, help="paired runs per system; medians are shown")
    args = parser.parse_args()

    env = dict(os.environ, **ONE_CORE)
    # compile the numba kernels once so that no row pays for it
    subprocess.run([sys.executable, "-m", "aspect_dist", "solve", "noon3"], env=env, check=True,
                   stdout=subprocess.DEVNULL)
    phc = shutil.which("phc")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.systems:
            runs = [_paired_run(name, args.seed, Path(tmp), env, phc) for _ in range(args.repeat)]
            row = dict(runs[0])
            row["rss"] = max(r["rss"] for r in runs)
            for key in ("cells", "tracking", "time", "td_time", "phc_time"):
                if key in row:
                    row[key] = statistics.median(r[key] for r in runs)
            if phc:
                row["ratio"] = statistics.median(r["time"] / r["phc_time"] for r in runs)
            rows.append(row)

    head = (f"{'system':10} {'start':12} {'paths':>6} {'roots':>6} {'failed':>6} {'cells s':>7} {'track s':>7} "
            f"{'wall s':>7} {'MiB':>5} {'TD paths':>8} {'TD s':>6}")
    if phc:
        head += f" {'phc roots':>9} {'phc s':>7} {'ratio':>6}"
    print(head)
    for r in rows:
        line = (f"{r['system']:10} {r['start']:12} {r['paths']:6d} {r['roots']:6d} {r['failed']:6d} "
                f"{r['cells']:7.2f} {r['tracking']:7.2f} {r['time']:7.2f} {r['rss']:5d} {r['td_paths']:8d} "
                f"{r['td_time']:6.2f}")
        if phc:
            line += f" {str(r['phc_roots']):>9} {r['phc_time']:7.2f} {r['ratio']:6.2f}"
        print(line)
    if not phc:
        print("(phc not found: install PHCpack with `apt-get install -y phcpack` for the reference columns)")


if __name__ == "__main__":
    main()
