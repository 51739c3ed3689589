#!/usr/bin/env bash
# Usage: precompute.sh SCHEDULER DEGREE [aspect-dist precompute options...]
# The generic data of DEGREE (`aspect-dist precompute`) on the dask cluster at SCHEDULER
# (tcp://HOST:PORT), resumed until it is done: each finished task is checkpointed beside the data,
# a worker lost is replaced by its nanny and its tasks rerun elsewhere, and where the cluster
# itself is lost or not up yet (an error line "aspect-dist: error: scheduler: ..."), the command is
# run again after WAIT seconds (default 60), up to ATTEMPTS times in all (default 20), tracking
# only the paths still missing.  Any other error ends the script with the command's status.
set -uo pipefail
if (( $# < 2 )); then
    echo "precompute.sh: expected SCHEDULER DEGREE [options]" >&2
    exit 2
fi
scheduler=$1; degree=$2; shift 2
attempts=${ATTEMPTS:-20}; wait=${WAIT:-60}
python=${ASPECT_DIST_VENV:+$ASPECT_DIST_VENV/bin/}python
errors=$(mktemp)
trap 'rm -f "$errors"' EXIT
for ((attempt = 1; ; attempt++)); do
    # stderr goes on to the terminal as it comes (the progress of a long solve), and to a file
    { "$python" -m aspect_dist precompute --degree "$degree" --backend dask --scheduler "$scheduler" "$@" \
        2>&1 1>&3 | tee "$errors" >&2; } 3>&1
    status=${PIPESTATUS[0]}
    if (( status == 0 )) || ! grep -q "^aspect-dist: error: scheduler:" "$errors"; then
        exit "$status"
    fi
    if (( attempt >= attempts )); then
        echo "precompute.sh: the cluster was lost $attempt times; stopping (run the script again to resume)" >&2
        exit "$status"
    fi
    echo "precompute.sh: the cluster was lost (attempt $attempt of $attempts); resuming in $wait s" >&2
    sleep "$wait"
done
