#!/usr/bin/env bash
# A musclesim study as a Slurm job array: one task per shard, each writing its own shard folder
# on the shared file system; `musclesim merge` then writes the complete outputs, byte-identical
# to a one-machine run. Submit from the folder holding the study file:
#
#   sbatch --array=0-3 examples/slurm/cohort.sbatch examples/studies/cohort.xml shards
#   # when every task has finished (squeue -h -j JOBID is empty):
#   musclesim merge shards/shard-* --out cohort
#
# The array must be contiguous (--array=A-B or A-B:S): task i runs shard
# (SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN) / SLURM_ARRAY_TASK_STEP of SLURM_ARRAY_TASK_COUNT
# (`--shard slurm`). A failed task can be rerun alone (sbatch --array=2 ...) and merged.
# For `musclesim sensitivity`, set MUSCLESIM_COMMAND=sensitivity.
#
#SBATCH --job-name=musclesim-study
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=musclesim-%A_%a.log
set -euo pipefail

study=${1:?usage: sbatch --array=0-(N-1) cohort.sbatch STUDY.xml SHARD_ROOT}
root=${2:?usage: sbatch --array=0-(N-1) cohort.sbatch STUDY.xml SHARD_ROOT}
command=${MUSCLESIM_COMMAND:-cohort}
musclesim=${MUSCLESIM:-musclesim}

mkdir -p "$root"
exec "$musclesim" "$command" "$study" --shard slurm \
    --out "$root/shard-${SLURM_ARRAY_TASK_ID}" \
    --jobs "${SLURM_CPUS_PER_TASK:-1}" --quiet
