"""Solve on a dask cluster made of MPI ranks: ``mpiexec -n N python dask-mpi-solve.py SYSTEM OUT``.

Rank 0 runs the dask scheduler, rank 1 this script's client code, ranks 2..N-1 the workers.
"""

import sys
from pathlib import Path

from dask_mpi import initialize
from distributed import Client

import aspect_dist as ad

if __name__ == "__main__":
    initialize(nthreads=1, dashboard=False)          # returns on rank 1 only
    system, out = sys.argv[1], Path(sys.argv[2])
    with Client() as client:
        address = client.scheduler.address
    result = ad.solve(ad.example_system(system) if not Path(system).exists() else ad.read_phc(system),
                      backend="dask", scheduler=address)
    out.write_text(result.to_json() + "\n")
    print(result)
