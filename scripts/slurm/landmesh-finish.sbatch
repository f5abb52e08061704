#!/usr/bin/env bash
# landmesh finish after every shard of a sharded run (see landmesh.sbatch):
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID scripts/slurm/landmesh-finish.sbatch DIR
#
# Exit 2 (nothing written) when a shard is missing or failed; its line names them.
#SBATCH --job-name=landmesh-finish
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --output=landmesh-finish-%j.log
set -euo pipefail
export GLIBC_TUNABLES="${GLIBC_TUNABLES:-glibc.malloc.hugetlb=1}"  # as landmesh.sbatch
if [ $# -ne 1 ]; then
  echo "landmesh-finish.sbatch: usage: sbatch [--dependency=afterok:JOB] $0 DIR" >&2
  exit 2
fi
exec "${LANDMESH:-landmesh}" finish --out "$1" --threads "${SLURM_CPUS_PER_TASK:-0}" --quiet
