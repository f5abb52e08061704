#!/usr/bin/env bash
# The Kubernetes runbook: the shared volume, the shards (an Indexed Job),
# and, once every shard has succeeded, finish. Put the inputs on the volume
# first (/shared/input/dsm.tif and ortho.tif, e.g. with kubectl cp into a
# pod that mounts it), and set the number of shards in shards.yaml
# (completions and --shard auto/N, the same N).
#
#   deploy/kubernetes/run.sh [TIMEOUT]     (default 24h)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
timeout="${1:-24h}"
kubectl apply -f "$here/storage.yaml"
kubectl apply -f "$here/shards.yaml"
kubectl wait --for=condition=complete job/landmesh-shards --timeout="$timeout"
kubectl apply -f "$here/finish.yaml"
kubectl wait --for=condition=complete job/landmesh-finish --timeout="$timeout"
kubectl logs job/landmesh-finish
