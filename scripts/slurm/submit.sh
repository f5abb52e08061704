#!/usr/bin/env bash
# Submits a sharded landmesh run to Slurm: a job array of N shards
# (landmesh.sbatch, one shard per task), then the finish job, which starts
# only when every task succeeded (--dependency=afterok) and is cancelled if
# one fails (--kill-on-invalid-dep=yes). Prints the two job ids.
#
#   scripts/slurm/submit.sh N --dsm DSM [--ortho ORTHO] --out DIR [run options]
#   scripts/slurm/submit.sh --finish DIR [JOB]   (finish alone, after JOB if given: e.g.
#                                                 after running failed shards again)
#
# sbatch options go through the environment (sbatch reads SBATCH_PARTITION,
# SBATCH_ACCOUNT, SBATCH_TIMELIMIT, ...); SHARDS_AT_ONCE=K limits the tasks
# running at once (--array=0-N%K); LANDMESH is the landmesh binary (default:
# landmesh on the nodes' PATH).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
usage() {
  echo "usage: $0 N --dsm DSM [--ortho ORTHO] --out DIR [landmesh run options] | $0 --finish DIR [JOB]" >&2
  exit 2
}
[ $# -ge 1 ] || usage
if [ "$1" = "--finish" ]; then
  [ $# -eq 2 ] || [ $# -eq 3 ] || usage
  after=()
  [ $# -eq 3 ] && after=(--dependency="afterok:$3" --kill-on-invalid-dep=yes)
  finish=$(sbatch --parsable "${after[@]}" "$here/landmesh-finish.sbatch" "$2")
  echo "finish: job ${finish%%;*}"
  exit 0
fi
n=$1
shift
[[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "submit.sh: N must be a positive number of shards, got '$n'" >&2; exit 2; }
out=""
args=("$@")
for ((i = 0; i < ${#args[@]}; i++)); do
  case "${args[$i]}" in
    --out) out="${args[$((i + 1))]:-}" ;;
    --out=*) out="${args[$i]#--out=}" ;;
    --shard | --shard=*) echo "submit.sh: give no --shard: each task takes its own (auto/$n)" >&2; exit 2 ;;
  esac
done
[ -n "$out" ] || { echo "submit.sh: --out DIR is required (a folder all nodes share)" >&2; exit 2; }
range="0-$((n - 1))${SHARDS_AT_ONCE:+%$SHARDS_AT_ONCE}"
array=$(LANDMESH_SHARDS="$n" sbatch --parsable --array="$range" "$here/landmesh.sbatch" "$@")
array=${array%%;*}  # "id;cluster" on federated sites
finish=$(sbatch --parsable --dependency="afterok:$array" --kill-on-invalid-dep=yes "$here/landmesh-finish.sbatch" "$out")
echo "shards: job $array (tasks $range); finish: job ${finish%%;*}"
