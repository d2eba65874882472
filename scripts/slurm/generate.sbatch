#!/usr/bin/env bash
# One shard of a sharded `posecast generate`, as a task of a Slurm job array: task I of N
# renders its deterministic, frame-balanced slice of the run into $POSECAST_PARTS/shard-I.
# scripts/slurm/submit submits it with the merge job; by hand:
#
#   POSECAST_PARTS=/shared/run1/parts POSECAST_SHARDS=64 POSECAST_FRAMES=200 \
#     sbatch --array=0-63 scripts/slurm/generate.sbatch
#
# Environment (sbatch passes the submitter's environment on):
#   POSECAST           the posecast binary (default: posecast on PATH)
#   POSECAST_PARTS     folder of the part folders, on a file system every node sees (required)
#   POSECAST_SHARDS    N, the number of shards (default: SLURM_ARRAY_TASK_COUNT); task ids are
#                      0..N-1
#   POSECAST_SCENARIO  scenario YAML (default: the embedded default scenario)
#   POSECAST_FRAMES    --frames, at most this many frames per sequence (default: all)
#   POSECAST_SEED      --seed (default: the scenario's)
#   POSECAST_THREADS   posecast's worker threads (default: the task's CPUs, SLURM_CPUS_PER_TASK,
#                      else 1); give the array more CPUs per task with sbatch -c
# Frames per core-second, bytes per frame and how many shards to use: README, "Scale-out on
# Slurm and Kubernetes".
#SBATCH --job-name=posecast-generate
set -euo pipefail
posecast=${POSECAST:-posecast}
: "${POSECAST_PARTS:?POSECAST_PARTS must name the folder of the part folders}"
: "${SLURM_ARRAY_TASK_ID:?not a Slurm array task: submit with sbatch --array=0-(N-1)}"
shards=${POSECAST_SHARDS:-${SLURM_ARRAY_TASK_COUNT:-}}
[ -n "$shards" ] || { echo "posecast-slurm: set POSECAST_SHARDS (N)" >&2; exit 2; }
if [ "$SLURM_ARRAY_TASK_ID" -ge "$shards" ]; then
  echo "posecast-slurm: array task $SLURM_ARRAY_TASK_ID is outside shards 0..$((shards - 1))" >&2
  exit 2
fi
args=()
[ -n "${POSECAST_SCENARIO:-}" ] && args+=("$POSECAST_SCENARIO")
args+=(--out "$POSECAST_PARTS/shard-$SLURM_ARRAY_TASK_ID" --shard "$SLURM_ARRAY_TASK_ID/$shards")
[ -n "${POSECAST_FRAMES:-}" ] && args+=(--frames "$POSECAST_FRAMES")
[ -n "${POSECAST_SEED:-}" ] && args+=(--seed "$POSECAST_SEED")
export POSECAST_THREADS=${POSECAST_THREADS:-${SLURM_CPUS_PER_TASK:-1}}
echo "posecast-slurm: $(hostname) task $SLURM_ARRAY_TASK_ID/$shards: $posecast generate ${args[*]}"
exec "$posecast" generate "${args[@]}"
