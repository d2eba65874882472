#!/usr/bin/env bash
# The merge after a sharded `posecast generate` (scripts/slurm/generate.sbatch): assembles
# $POSECAST_PARTS/shard-0 .. shard-(N-1) into $POSECAST_OUT, byte-identical to a single
# `posecast generate --out $POSECAST_OUT` of the same scenario, seed and --frames. A missing or
# duplicate shard fails the job, naming it. scripts/slurm/submit submits it after the array;
# by hand:
#
#   POSECAST_PARTS=/shared/run1/parts POSECAST_SHARDS=64 POSECAST_OUT=/shared/run1/out \
#     sbatch --dependency=afterok:ARRAY_JOB_ID scripts/slurm/merge.sbatch
#
# Environment: POSECAST (the binary, default posecast on PATH), POSECAST_PARTS, POSECAST_SHARDS
# (N) and POSECAST_OUT, all required. The merge is I/O-bound; its time and the sizes to expect:
# README, "Scale-out on Slurm and Kubernetes".
#SBATCH --job-name=posecast-merge
set -euo pipefail
posecast=${POSECAST:-posecast}
: "${POSECAST_PARTS:?POSECAST_PARTS must name the folder of the part folders}"
: "${POSECAST_SHARDS:?POSECAST_SHARDS must give the number of shards}"
: "${POSECAST_OUT:?POSECAST_OUT must name the merged output folder}"
parts=()
for ((i = 0; i < POSECAST_SHARDS; i++)); do parts+=("$POSECAST_PARTS/shard-$i"); done
echo "posecast-slurm: $(hostname): $posecast merge of $POSECAST_SHARDS parts into $POSECAST_OUT"
exec "$posecast" merge "${parts[@]}" --out "$POSECAST_OUT"
