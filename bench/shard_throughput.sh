#!/usr/bin/env bash
# Sharded generation on this machine: the default scenario rendered by one process, then as N
# shard processes at once (as a job array would run them on one node) and merged. Prints the
# frames per second of each, their ratio (same frames, same machine, same run), the merge's
# cost, the partition's balance, the bytes per frame of each output, and, last, one JSON line.
#
#   bench/shard_throughput.sh [POSECAST] [--frames F] [--shards N] [--repeats R]
#
# Each run is repeated R times (default 3) and the median is reported: the machine is shared.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
posecast=$here/build/bin/posecast
frames=50
shards=4
repeats=3
while [ $# -gt 0 ]; do
  case $1 in
    --frames) frames=$2; shift 2 ;;
    --shards) shards=$2; shift 2 ;;
    --repeats) repeats=$2; shift 2 ;;
    -*) echo "shard_throughput: unknown option $1" >&2; exit 2 ;;
    *) posecast=$1; shift ;;
  esac
done
[ -x "$posecast" ] || { echo "shard_throughput: no posecast at $posecast (build first)" >&2; exit 2; }
work=$(mktemp -d "${TMPDIR:-/tmp}/posecast-shard-bench.XXXXXX")
trap 'rm -rf "$work"' EXIT

now() { date +%s.%N; }
calc() { awk "BEGIN { printf \"%.6f\", $1 }"; }
median() { sort -g | awk '{v[NR]=$1} END {print (NR % 2) ? v[(NR+1)/2] : (v[NR/2] + v[NR/2+1]) / 2}'; }

total=$("$posecast" generate --plan-shards "$shards" --frames "$frames" | head -1 | awk '{print $1}')
balance=$("$posecast" generate --plan-shards "$shards" --frames "$frames" | tail -1 | awk '{print $NF}')
single_s=() sharded_s=() merge_s=()
for r in $(seq "$repeats"); do
  rm -rf "$work/single" "$work/parts" "$work/merged"
  t0=$(now)
  "$posecast" generate --out "$work/single" --frames "$frames" > "$work/single.log"
  t1=$(now)
  mkdir -p "$work/parts"
  for i in $(seq 0 $((shards - 1))); do
    "$posecast" generate --out "$work/parts/shard-$i" --frames "$frames" --shard "$i/$shards" \
      > "$work/parts/shard-$i.log" &
  done
  wait
  t2=$(now)
  parts=()
  for i in $(seq 0 $((shards - 1))); do parts+=("$work/parts/shard-$i"); done
  "$posecast" merge "${parts[@]}" --out "$work/merged" > "$work/merge.log"
  t3=$(now)
  single_s+=("$(calc "$t1 - $t0")")
  sharded_s+=("$(calc "$t2 - $t1")")
  merge_s+=("$(calc "$t3 - $t2")")
  # the merged folder must be the single run's
  a=$(cd "$work/single" && find . -type f | sort | xargs sha256sum | sha256sum)
  b=$(cd "$work/merged" && find . -type f | sort | xargs sha256sum | sha256sum)
  [ "$a" = "$b" ] || { echo "shard_throughput: the merged folder differs from the single run" >&2; exit 1; }
done
single=$(printf '%s\n' "${single_s[@]}" | median)
sharded=$(printf '%s\n' "${sharded_s[@]}" | median)
merge=$(printf '%s\n' "${merge_s[@]}" | median)
cores=$(nproc)
single_fps=$(calc "$total / $single")
sharded_fps=$(calc "$total / ($sharded + $merge)")
ratio=$(calc "$sharded_fps / $single_fps")
per_core=$(calc "$single_fps / $cores")
printf 'default scenario, --frames %s: %s frames, %s shards (balance %s), %s cores, median of %s\n' \
  "$frames" "$total" "$shards" "$balance" "$cores" "$repeats"
printf '  one process:            %6.2f s  %7.1f frames/s  (%.1f frames per core-second)\n' \
  "$single" "$single_fps" "$per_core"
printf '  %d shard processes:      %6.2f s, merge %.2f s: %7.1f frames/s end to end\n' \
  "$shards" "$sharded" "$merge" "$sharded_fps"
printf '  ratio sharded / single: %.3f (the merged folder equals the single run)\n' "$ratio"
# bytes per frame of each output, from the single run
printf '  bytes per frame:'
json_bytes=""
for out in depth labels cloud previews occlusion amodal_labels; do
  n=$(find "$work/single" -path "*/$out/*" -type f | wc -l)
  [ "$n" -gt 0 ] || continue
  b=$(find "$work/single" -path "*/$out/*" -type f -printf '%s\n' | awk '{s+=$1} END {print s}')
  per=$(calc "$b / $total")
  printf ' %s %.0f' "$out" "$per"
  json_bytes+=$(printf '"%s":%.0f,' "$out" "$per")
done
itop=$(find "$work/single/itop" -type f -printf '%s\n' | awk '{s+=$1} END {print s+0}')
records=$(find "$work/single" -maxdepth 2 -type f \( -name '*.csv' -o -name '*.json' -o -name '*.jsonl' \) -printf '%s\n' | awk '{s+=$1} END {print s+0}')
all=$(du -sb "$work/single" | awk '{print $1}')
printf ' itop %.0f records %.0f, all %.0f\n' "$(calc "$itop / $total")" \
  "$(calc "$records / $total")" "$(calc "$all / $total")"
printf '{"bench":"shards","frames":%s,"shards":%s,"cores":%s,"balance":%s,"single_s":%.3f,"sharded_s":%.3f,"merge_s":%.3f,"single_fps":%.2f,"sharded_fps":%.2f,"ratio_sharded_to_single":%.4f,"frames_per_core_second":%.2f,"bytes_per_frame":{%s"itop":%.0f,"records":%.0f,"all":%.0f}}\n' \
  "$total" "$shards" "$cores" "$balance" "$single" "$sharded" "$merge" "$single_fps" \
  "$sharded_fps" "$ratio" "$per_core" "$json_bytes" "$(calc "$itop / $total")" \
  "$(calc "$records / $total")" "$(calc "$all / $total")"
