#!/usr/bin/env bash
# One distributed solve as a SLURM batch job: rank 0 schedules, the other ranks track paths.
#
#   sbatch [SBATCH OPTIONS] slurm.sbatch [SYSTEM [SOLVE OPTIONS...]]
#
# SYSTEM is a PHCpack file or a built-in name (cyclic7, katsura8, ...); without it, $SYSTEM or
# cyclic7.  SOLVE OPTIONS go to `aspect-dist solve` unchanged (e.g. --seed 3).  Options given to
# sbatch override the #SBATCH lines below: `sbatch --ntasks=33 slurm.sbatch katsura8`.
#
# sbatch hands the submitting shell's environment to the job, so these can be set there:
#   ASPECT_DIST_VENV  the Python environment aspect-dist is installed in (default: the active one,
#                     $VIRTUAL_ENV, else .venv in the directory the job was submitted from)
#   OUTPUT            the result's JSON file (default: NAME.json, NAME the system's file name
#                     without .phc, in the job's working directory)
#   CHECKPOINT        the checkpoint file (default: NAME.ckpt beside it; set it empty for none);
#                     a job resubmitted after a time-out or a failure tracks only missing paths
#   MPIEXEC           the launcher (default: the environment's own mpiexec)
#SBATCH --job-name=aspect-dist
#SBATCH --ntasks=9                 # 1 scheduling rank + 8 tracking ranks; at least 2
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
#SBATCH --output=aspect-dist-%j.log
set -euo pipefail

system=${1:-${SYSTEM:-cyclic7}}
if (( $# > 0 )); then shift; fi
name=$(basename "$system" .phc)
output=${OUTPUT:-$name.json}
checkpoint=${CHECKPOINT-$name.ckpt}
venv=${ASPECT_DIST_VENV:-${VIRTUAL_ENV:-${SLURM_SUBMIT_DIR:-$PWD}/.venv}}
mpiexec=${MPIEXEC:-$venv/bin/mpiexec}
ntasks=${SLURM_NTASKS:-2}

if [[ ! -x $venv/bin/python ]]; then
    echo "slurm.sbatch: no Python environment at $venv (set ASPECT_DIST_VENV)" >&2
    exit 2
fi
if (( ntasks < 2 )); then
    echo "slurm.sbatch: --backend mpi needs at least 2 tasks (got $ntasks)" >&2
    exit 2
fi

# The ranks are the parallelism: one thread each.
export NUMBA_NUM_THREADS=${NUMBA_NUM_THREADS:-1} OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}

solve=(solve "$system" --backend mpi --json "$output")
if [[ -n $checkpoint ]]; then
    solve+=(--checkpoint "$checkpoint")
fi

# mpiexec is MPICH's Hydra from the environment (the `mpich` wheel mpi4py is built against), so
# the job needs neither the cluster's MPI nor a `srun --mpi=...` plugin matching it.  Inside an
# allocation Hydra reads the nodes from SLURM and starts one proxy per node through `srun`; each
# proxy's step gets all of the job's CPUs on its node and forks that node's ranks.  This works
# on one node and on several.  Where `srun` cannot start steps, HYDRA_LAUNCHER=ssh makes Hydra
# reach the nodes itself (HYDRA_LAUNCHER=fork: one node only).
echo "aspect-dist: $ntasks ranks on ${SLURM_JOB_NODELIST:-$(hostname)}: $system -> $output"
exec "$mpiexec" -n "$ntasks" "$venv/bin/python" -m aspect_dist "${solve[@]}" "$@"
