#!/usr/bin/env bash
# The generic data of one degree (`aspect-dist precompute`) as a chain of SLURM batch jobs.
#
#   sbatch [SBATCH OPTIONS] precompute.sbatch DEGREE [PRECOMPUTE OPTIONS...]
#
# Rank 0 schedules, the other ranks track the start paths of each event curve's critical system,
# one curve after another.  Every finished task is checkpointed beside the data as it arrives, and
# each curve's solutions are written when it is done, so a job that is stopped (its time limit, a
# node lost, scancel) loses only the tasks in flight.  Before it starts, a job submits its
# successor with --dependency=afterany on itself: the successor resumes where the job stopped,
# and a job that completes the degree cancels its successor.  So one sbatch carries the whole
# solve through RESUBMIT time limits.  PRECOMPUTE OPTIONS go to `aspect-dist precompute`
# unchanged (e.g. --kinds cusp_crossing --seed 1).
#
# sbatch hands the submitting shell's environment to the job, so these can be set there:
#   ASPECT_DIST_VENV  the Python environment aspect-dist is installed in (default: the active one,
#                     $VIRTUAL_ENV, else .venv in the directory the job was submitted from)
#   DATA              the folder the data goes to (default: aspect-dist's cache, $ASPECT_DIST_CACHE
#                     else ~/.cache/aspect-dist, where `--critical generic` looks for it)
#   RESUBMIT          how many successors may follow this job (default 8); 0 for none
#   MPIEXEC           the launcher (default: the environment's own mpiexec)
#SBATCH --job-name=aspect-dist-precompute
#SBATCH --ntasks=65                # 1 scheduling rank + 64 tracking ranks; at least 2
#SBATCH --cpus-per-task=1
#SBATCH --time=12:00:00
#SBATCH --output=aspect-dist-precompute-%j.log
set -euo pipefail

if (( $# < 1 )); then
    echo "precompute.sbatch: expected the degree as the first argument" >&2
    exit 2
fi
degree=$1; shift
venv=${ASPECT_DIST_VENV:-${VIRTUAL_ENV:-${SLURM_SUBMIT_DIR:-$PWD}/.venv}}
mpiexec=${MPIEXEC:-$venv/bin/mpiexec}
ntasks=${SLURM_NTASKS:-2}
resubmit=${RESUBMIT:-8}

if [[ ! -x $venv/bin/python ]]; then
    echo "precompute.sbatch: no Python environment at $venv (set ASPECT_DIST_VENV)" >&2
    exit 2
fi
if (( ntasks < 2 )); then
    echo "precompute.sbatch: --backend mpi needs at least 2 tasks (got $ntasks)" >&2
    exit 2
fi

# The successor: this script as it was submitted (slurmd runs a copy of it), with the same
# tasks, time limit, partition and options, and one resubmission fewer.  It waits for this job
# to end, however it ends, and runs in this job's working directory.
successor=""
if [[ -n ${SLURM_JOB_ID:-} ]] && (( resubmit > 0 )); then
    job=$(scontrol show job "$SLURM_JOB_ID")
    field() { sed -n "s/.*[[:space:]]$1=\([^[:space:]]*\).*/\1/p" <<<" $job" | head -n 1; }
    successor=$(RESUBMIT=$((resubmit - 1)) sbatch --parsable --dependency="afterany:$SLURM_JOB_ID" \
        --ntasks="$ntasks" --time="$(field TimeLimit)" --partition="$(field Partition)" \
        --job-name="${SLURM_JOB_NAME:-aspect-dist-precompute}" "$(field Command)" "$degree" "$@")
    successor=${successor%%;*}
    echo "aspect-dist: job $successor resumes this one if it stops before the data is complete"
fi

# The ranks are the parallelism: one thread each.
export NUMBA_NUM_THREADS=${NUMBA_NUM_THREADS:-1} OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}

precompute=(precompute --degree "$degree" --backend mpi)
if [[ -n ${DATA:-} ]]; then
    precompute+=(--out "$DATA")
fi

# mpiexec is MPICH's Hydra from the environment, as in slurm.sbatch: inside an allocation it
# reads the nodes from SLURM and starts one proxy per node through `srun`.
echo "aspect-dist: $ntasks ranks on ${SLURM_JOB_NODELIST:-$(hostname)}: precompute --degree $degree $*"
status=0
"$mpiexec" -n "$ntasks" "$venv/bin/python" -m aspect_dist "${precompute[@]}" "$@" || status=$?
if (( status == 0 )) && [[ -n $successor ]]; then
    scancel "$successor"
    echo "aspect-dist: the data is complete; job $successor cancelled"
fi
exit "$status"
