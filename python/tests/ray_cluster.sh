#!/usr/bin/env bash
# Runs a command beside a two-node Ray cluster on 127.0.0.1, with AMCF_RAY_ADDRESS set to it.
# Run it inside a private network namespace that has only loopback, as root:
#   unshare -n bash python/tests/ray_cluster.sh VENV/bin COMMAND...
# (outside one, Ray picks the machine's outward address even with --node-ip-address=127.0.0.1).
# AMCF_RAY_NODES=1 starts the head node only.
set -euo pipefail
ip link set lo up
bin=$1
shift
export PATH="$bin:$PATH"
export RAY_USAGE_STATS_ENABLED=0
port=6380
ray get-auth-token --generate >/dev/null 2>&1 || true
trap 'ray stop --force >/dev/null 2>&1 || true' EXIT
ray start --head --node-ip-address=127.0.0.1 --port=$port --num-cpus=1 \
  --include-dashboard=false --disable-usage-stats >/dev/null
if [ "${AMCF_RAY_NODES:-2}" -ge 2 ]; then
  ray start --address=127.0.0.1:$port --node-ip-address=127.0.0.1 --num-cpus=1 \
    --disable-usage-stats >/dev/null
fi
AMCF_RAY_ADDRESS=127.0.0.1:$port "$@"
