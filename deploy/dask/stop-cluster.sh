#!/usr/bin/env bash
# Stops the processes whose ids start-cluster.sh recorded in cluster.pids.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
[ -f "$here/cluster.pids" ] || { echo "no cluster.pids in $here"; exit 0; }
while read -r pid; do kill "$pid" 2>/dev/null; done <"$here/cluster.pids"
sleep 2
while read -r pid; do kill -9 "$pid" 2>/dev/null; done <"$here/cluster.pids"
rm -f "$here/cluster.pids"
echo "dask cluster stopped"
