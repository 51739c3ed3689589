"""Solve on a dask cluster made of MPI ranks.

    mpiexec -n N python dask-mpi-solve.py SYSTEM OUT.json [--interface lo]

Rank 0 runs the dask scheduler, rank 1 this script's client code, ranks 2..N-1 the workers.
``SYSTEM`` is a PHCpack file or a built-in system name; ``--interface`` picks the network
interface the cluster listens on (``lo`` on one machine, the cluster network on several).
"""

import argparse
import logging
from pathlib import Path

from dask_mpi import initialize
from distributed import Client

import aspect_dist as ad

if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("system")
    parser.add_argument("out", type=Path)
    parser.add_argument("--interface", default=None)
    args = parser.parse_args()
    initialize(nthreads=1, dashboard=False, interface=args.interface)   # returns on rank 1 only
    logging.getLogger("distributed").setLevel(logging.CRITICAL)        # quiet cluster shutdown
    with Client() as client:
        address = client.scheduler.address
    system = ad.read_phc(args.system) if Path(args.system).exists() else ad.example_system(args.system)
    result = ad.solve(system, backend="dask", scheduler=address)
    args.out.write_text(result.to_json() + "\n")
    print(result)
