#!/usr/bin/env bash
# Usage: run-hostfile.sh HOSTFILE SYSTEM [aspect-dist solve options...]
# Starts one rank per slot listed in HOSTFILE (rank 0 schedules, the others track paths).
set -euo pipefail
hostfile=$1; system=$2; shift 2
venv=${ASPECT_DIST_VENV:-$(cd "$(dirname "$0")/../.." && pwd)/.venv}
ranks=$(grep -v '^\s*#' "$hostfile" | awk -F: 'NF { s += ($2 == "" ? 1 : $2) } END { print s }')
exec "$venv/bin/mpiexec" -f "$hostfile" -n "$ranks" "$venv/bin/python" -m aspect_dist solve "$system" \
    --backend mpi "$@"
