"""aspect-dist against PHCpack (``phc -b``) on the reference systems, side by side, one core each.

Each solve runs in its own process, so wall time and peak memory (max RSS) are those of a user
running the command: ``python -m aspect_dist solve NAME --json OUT`` against
``phc -b IN OUT``.  PHCpack is optional: without ``phc`` on the PATH its columns stay empty.

    python benchmarks/bench_solve.py [cyclic6 cyclic7 katsura7 katsura8] [--seed S]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

DEFAULT = ["cyclic6", "cyclic7", "katsura7", "katsura8"]
ONE_CORE = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
            "MKL_NUM_THREADS": "1"}


def run_timed(cmd: list[str], env=None) -> tuple[float, int, int]:
    """Wall seconds, peak RSS in MiB and exit status of one child process."""
    started = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - started
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed: {proc.stderr.read().decode()}")
    return wall, usage.ru_maxrss // 1024, proc.returncode


def phc_root_count(output: Path) -> int | None:
    """Finite solutions in a ``phc -b`` output file: its regular and singular solution counts,
    summed over the stages it reports them in (the blackbox solves some systems in pieces)."""
    text = output.read_text(errors="replace")
    counts = re.findall(r"number of (?:regular|singular) solutions\s*:\s*(\d+)", text, re.I)
    return sum(map(int, counts)) if counts else None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("systems", nargs="*", default=DEFAULT)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    from aspect_dist import example_system, write_phc

    env = dict(os.environ, **ONE_CORE)
    # compile the numba kernels once so that no row pays for it
    subprocess.run([sys.executable, "-m", "aspect_dist", "solve", "noon3"], env=env, check=True,
                   stdout=subprocess.DEVNULL)
    phc = shutil.which("phc")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.systems:
            out = Path(tmp) / f"{name}.json"
            wall, rss, _ = run_timed([sys.executable, "-m", "aspect_dist", "solve", name, "--seed",
                                      str(args.seed), "--json", str(out)], env)
            doc = json.loads(out.read_text())
            s = doc["summary"]
            row = {"system": name, "paths": s["paths"], "roots": s["nonsingular"] + s["singular"],
                   "real": s["real"], "failed": s["failed"], "time": wall, "rss": rss,
                   "paths_per_s": s["paths"] / wall}
            if phc:
                src, dst = Path(tmp) / f"{name}.phc", Path(tmp) / f"{name}.out"
                src.write_text(write_phc(example_system(name)))
                row["phc_time"], row["phc_rss"], _ = run_timed([phc, "-b", str(src), str(dst)], env)
                row["phc_roots"] = phc_root_count(dst)
            rows.append(row)

    head = f"{'system':10} {'paths':>6} {'roots':>6} {'real':>5} {'failed':>6} {'time s':>8} {'paths/s':>8} {'MiB':>5}"
    if phc:
        head += f" {'phc roots':>9} {'phc s':>7} {'ratio':>6}"
    print(head)
    for r in rows:
        line = (f"{r['system']:10} {r['paths']:6d} {r['roots']:6d} {r['real']:5d} {r['failed']:6d} "
                f"{r['time']:8.2f} {r['paths_per_s']:8.0f} {r['rss']:5d}")
        if phc:
            line += f" {str(r['phc_roots']):>9} {r['phc_time']:7.2f} {r['time'] / r['phc_time']:6.2f}"
        print(line)
    if not phc:
        print("(phc not found: install PHCpack with `apt-get install -y phcpack` for the reference columns)")


if __name__ == "__main__":
    main()
