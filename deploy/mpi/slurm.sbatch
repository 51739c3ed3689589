#!/usr/bin/env bash
#SBATCH --job-name=aspect-dist
#SBATCH --ntasks=9                 # 1 scheduling rank + 8 tracking ranks
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
#SBATCH --output=aspect-dist-%j.log
set -euo pipefail
SYSTEM=${SYSTEM:-cyclic7}
venv=${ASPECT_DIST_VENV:-$HOME/aspect-dist/.venv}
export NUMBA_NUM_THREADS=1 OMP_NUM_THREADS=1
srun --mpi=pmi2 "$venv/bin/python" -m aspect_dist solve "$SYSTEM" --backend mpi \
    --checkpoint "$SYSTEM.ckpt" --json "$SYSTEM.json"
