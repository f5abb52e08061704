#!/usr/bin/env bash
# One shard of a sharded landmesh run per task of a Slurm job array:
#
#   sbatch --array=0-$((N-1)) scripts/slurm/landmesh.sbatch --dsm DSM [--ortho ORTHO] --out DIR [run options]
#
# (scripts/slurm/submit.sh does this and chains the finish job.) N is
# LANDMESH_SHARDS, else the array's size (SLURM_ARRAY_TASK_COUNT); the shard
# index is the task's (--shard auto/N reads SLURM_ARRAY_TASK_ID), so number
# the tasks from 0. To run some shards again: LANDMESH_SHARDS=N sbatch
# --array=7,12 scripts/slurm/landmesh.sbatch (the same arguments). DIR
# must be on a file system every node mounts at the same path, the inputs
# too. A task that is requeued, resubmitted or run again by hand resumes
# (--resume) and ends with the same bytes; one that is already complete
# does nothing.
#SBATCH --job-name=landmesh
#SBATCH --cpus-per-task=2
#SBATCH --mem=1G
#SBATCH --requeue
#SBATCH --output=landmesh-%A_%a.log
set -euo pipefail
# glibc's heap on transparent huge pages: a shard's process faults in its
# working set in about 3 000 pages instead of 25 000 (about 0.3 CPU s each
# on a virtual machine; bench/shard_bench.py).
export GLIBC_TUNABLES="${GLIBC_TUNABLES:-glibc.malloc.hugetlb=1}"
shards="${LANDMESH_SHARDS:-${SLURM_ARRAY_TASK_COUNT:-}}"
if [ -z "${SLURM_ARRAY_TASK_ID:-}" ] || [ -z "$shards" ]; then
  echo "landmesh.sbatch: submit as a job array: sbatch --array=0-\$((N-1)) $0 --dsm DSM --out DIR ..." >&2
  exit 2
fi
args=("$@")
given() {  # whether the run options already hold $1
  local a
  for a in "${args[@]}"; do [[ "$a" == "$1" || "$a" == "$1="* ]] && return 0; done
  return 1
}
if given --shard; then
  echo "landmesh.sbatch: give no --shard: each task takes its own (auto/$shards)" >&2
  exit 2
fi
extra=(--shard "auto/$shards")
given --threads || extra+=(--threads "${SLURM_CPUS_PER_TASK:-0}")
given --resume || extra+=(--resume)
given --quiet || extra+=(--quiet)
exec "${LANDMESH:-landmesh}" run "${args[@]}" "${extra[@]}"
