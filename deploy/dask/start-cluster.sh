#!/usr/bin/env bash
# Usage: start-cluster.sh [HOST] [PORT] [WORKERS]
# Starts a dask scheduler and WORKERS single-threaded workers in the background, records their
# process ids in cluster.pids (next to this script) and waits until the workers have joined.
set -euo pipefail
host=${1:-127.0.0.1}; port=${2:-8786}; n=${3:-2}
here=$(cd "$(dirname "$0")" && pwd)
export DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False
python -m dask scheduler --host "$host" --port "$port" --no-dashboard >"$here/scheduler.log" 2>&1 &
echo $! >"$here/cluster.pids"
for i in $(seq 1 "$n"); do
    python -m dask worker "tcp://$host:$port" --nworkers 1 --nthreads 1 --no-dashboard \
        --name "worker-$i" >"$here/worker-$i.log" 2>&1 &
    echo $! >>"$here/cluster.pids"
done
python - "$host" "$port" "$n" <<'PY'
import sys
from distributed import Client
host, port, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
with Client(f"tcp://{host}:{port}", timeout="30s") as client:
    client.wait_for_workers(n, timeout=120)
print(f"dask cluster at tcp://{host}:{port} with {n} workers")
PY
