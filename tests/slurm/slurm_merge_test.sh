#!/usr/bin/env bash
# The sharded generation on a real, private, single-node Slurm cluster: brings up its own
# munged, slurmctld and slurmd on localhost (own key, socket, ports, state and logs in a
# temporary folder; no system daemon is used or touched), runs `posecast generate --frames K`
# locally, submits the same run as arrays of 1, 2, 4 and 7 tasks, each with its merge, through
# scripts/slurm/submit, and compares each merged folder with the single run file by file
# (sha256).
#
#   tests/slurm/slurm_merge_test.sh [--dummy] [POSECAST]
#
# POSECAST (argument or environment) is the binary, default build/bin/posecast of this clone;
# --dummy checks the cluster and the scripts with a stand-in posecast (each shard writes one
# line, the merge joins them) and needs no build. FRAMES (default 8) is --frames, SHARDS
# (default "1 2 4 7") the arrays' sizes, SLURM_TEST_TIMEOUT (default 150) the seconds the jobs
# may take,
# KEEP_TMP=1 keeps the temporary folder. Prints PASS and exits 0, or FAIL with the queue, the
# job logs and the daemons' logs and exits 1; prints SKIP and exits 0 only when Slurm can not
# run here (its daemons are not installed, or do not come up within 30 s).
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
dummy=0
if [ "${1:-}" = "--dummy" ]; then dummy=1; shift; fi
posecast=${1:-${POSECAST:-$repo/build/bin/posecast}}
frames=${FRAMES:-8}
shard_counts=${SHARDS:-1 2 4 7}
timeout_s=${SLURM_TEST_TIMEOUT:-150}
start_timeout_s=30
start_time=$SECONDS

log() { echo "slurm test: $*"; }
skip() { log "SKIP: $*"; exit 0; }
fail() { log "FAIL: $*"; diagnostics; exit 1; }

for d in munged mungekey slurmctld slurmd sbatch squeue scontrol sinfo; do
  command -v "$d" >/dev/null || skip "$d is not installed (scripts/deps installs slurm-wlm and munge)"
done
if [ "$dummy" -eq 0 ]; then
  [ -x "$posecast" ] || fail "no posecast binary at $posecast (build it: scripts/build)"
  posecast=$(realpath "$posecast")
  "$posecast" generate --help 2>/dev/null | grep -q -- --shard ||
    fail "$posecast has no 'generate --shard'"
fi

# the commands of an outer Slurm job or a user's defaults must not steer this cluster's
while read -r v; do unset "$v"; done < <(env | sed -n 's/^\(\(SLURM\|SBATCH\|SQUEUE\|SINFO\)_[A-Za-z0-9_]*\)=.*/\1/p')

tmp=$(mktemp -d "${TMPDIR:-/tmp}/posecast-slurm.XXXXXX")
chmod 755 "$tmp" # munged wants its socket's folder searchable by all
pids=()           # the daemons this script started, stopped in this order's reverse
jobs_submitted=()

cleanup() {
  local rc=$?
  set +e
  if [ ${#jobs_submitted[@]} -gt 0 ] && [ -n "${SLURM_CONF:-}" ]; then
    scancel "${jobs_submitted[@]}" 2>/dev/null
    for _ in $(seq 20); do
      [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
      sleep 0.5
    done
  fi
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do kill "${pids[i]}" 2>/dev/null; done
  for p in "${pids[@]}"; do
    for _ in $(seq 40); do kill -0 "$p" 2>/dev/null || break; sleep 0.25; done
    kill -0 "$p" 2>/dev/null && kill -KILL "$p" 2>/dev/null
    wait "$p" 2>/dev/null
  done
  if [ "${KEEP_TMP:-0}" = 1 ]; then log "kept $tmp"; else rm -rf "$tmp"; fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# the daemons' logs, their stderr where they died before opening the log, the jobs' output
tail_logs() {
  local f
  for f in "$tmp"/log/*.log "$tmp"/log/*.err "$tmp"/parts-*/logs/*.out; do
    [ -s "$f" ] || continue
    [[ "$f" == *.err ]] && [ -s "${f%.err}.log" ] && continue
    echo "----- tail of ${f#"$tmp"/}"
    tail -n 20 "$f"
  done
}

diagnostics() {
  set +e
  [ -n "${SLURM_CONF:-}" ] || { tail_logs; return 0; }
  echo "----- squeue"
  squeue -a -o '%.12i %.20j %.10T %.12r %N' 2>&1
  echo "----- sinfo"
  sinfo -N -o '%N %T %c %m %E' 2>&1
  local j
  for j in "${jobs_submitted[@]}"; do
    echo "----- scontrol show job $j"
    scontrol -o show job "$j" 2>&1 | grep -o '^JobId=[^ ]*\|ArrayTaskId=[^ ]*\|JobState=[^ ]*\|Reason=[^ ]*\|ExitCode=[^ ]*' |
      paste -sd' '
  done
  echo "----- sacct"
  sacct -j "$(IFS=,; echo "${jobs_submitted[*]}")" 2>&1 | head -n 20
  tail_logs
}

# a pair of free TCP ports on the loopback for slurmctld and slurmd
port_taken() { (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }
port=""
for ((p = 26817 + 2 * (RANDOM % 100); p < 27817; p += 2)); do
  if ! port_taken "$p" && ! port_taken $((p + 1)); then port=$p; break; fi
done
[ -n "$port" ] || fail "no free pair of TCP ports in 26817..27817"

mkdir -p "$tmp"/{munge,state,spool,log,run}
chmod 700 "$tmp/state" "$tmp/spool"
munge_socket=$tmp/munge/munge.socket
mungekey --create --keyfile="$tmp/munge/munge.key" --bits=1024 >/dev/null 2>&1 ||
  dd if=/dev/urandom of="$tmp/munge/munge.key" bs=128 count=1 status=none
chmod 600 "$tmp/munge/munge.key"
munged --foreground --socket="$munge_socket" --key-file="$tmp/munge/munge.key" \
  --pid-file="$tmp/munge/munged.pid" --log-file="$tmp/log/munged.log" \
  --seed-file="$tmp/munge/munged.seed" >"$tmp/log/munged.err" 2>&1 &
pids+=($!)
for _ in $(seq 20); do [ -S "$munge_socket" ] && break; sleep 0.25; done
[ -S "$munge_socket" ] || { tail_logs; skip "the private munged did not come up"; }

node=$(hostname -s)
# the node as slurmd sees it (CPUs, sockets, cores, threads, RealMemory), on the loopback
node_line=$(slurmd -C 2>/dev/null | head -n 1)
[[ "$node_line" == NodeName=* ]] || skip "slurmd -C does not describe this machine: '$node_line'"
node_line="NodeName=$node NodeAddr=127.0.0.1 ${node_line#NodeName=* } State=UNKNOWN"
export SLURM_CONF=$tmp/slurm.conf
cat >"$SLURM_CONF" <<EOF
ClusterName=posecast-test
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=$(id -un)
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$munge_socket
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SwitchType=switch/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/builtin
SchedulerParameters=sched_interval=1
DependencyParameters=kill_invalid_depend
ReturnToService=2
MinJobAge=600
MailProg=/bin/true
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/run/slurmctld.pid
SlurmdPidFile=$tmp/run/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
$node_line
PartitionName=test Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF

slurmctld -D -i -f "$SLURM_CONF" >"$tmp/log/slurmctld.err" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" -N "$node" >"$tmp/log/slurmd.err" 2>&1 &
pids+=($!)
names=(munged slurmctld slurmd)
state="" died=""
for ((t = 0; t < 4 * start_timeout_s; t++)); do
  state=$(sinfo -h -N -n "$node" -o %T 2>/dev/null || true)
  [ "$state" = idle ] && break
  for i in "${!pids[@]}"; do kill -0 "${pids[i]}" 2>/dev/null || died=${names[i]}; done
  [ -z "$died" ] || break
  sleep 0.25
done
if [ "$state" != idle ]; then
  tail_logs
  [ -z "$died" ] || skip "the private $died exited before node $node came up (its log above)"
  skip "the private slurmctld and slurmd did not bring node $node up within ${start_timeout_s} s" \
    "(node state '${state:-none}')"
fi
log "private cluster up in $((SECONDS - start_time)) s: node $node ($(sinfo -h -o '%c CPUs, %m MB'))," \
  "ports $port-$((port + 1))"

if [ "$dummy" -eq 1 ]; then
  # a stand-in posecast: each shard writes its index, the merge joins the parts in order
  posecast=$tmp/fake-posecast
  cat >"$posecast" <<'EOF'
#!/usr/bin/env bash
set -euo pipefail
cmd=$1; shift; parts=(); out=""; shard=""
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out=$2; shift 2 ;; --shard) shard=$2; shift 2 ;; --frames | --seed) shift 2 ;;
    *) parts+=("$1"); shift ;;
  esac
done
mkdir -p "$out"
case "$cmd" in
  generate) echo "shard $shard on $(hostname -s)" >"$out/part.txt" ;;
  merge) for p in "${parts[@]}"; do cat "$p/part.txt"; done >"$out/all.txt" ;;
esac
EOF
  chmod +x "$posecast"
fi

# every array and its merge at once: the cluster runs them side by side
declare -A array_of merge_of
for shards in $shard_counts; do
  submitted=$("$repo/scripts/slurm/submit" --shards "$shards" --parts "$tmp/parts-$shards" \
    --out "$tmp/merged-$shards" --frames "$frames" --posecast "$posecast")
  array_job=$(sed -n 's/^array_job=//p' <<<"$submitted")
  merge_job=$(sed -n 's/^merge_job=//p' <<<"$submitted")
  [ -n "$array_job" ] && [ -n "$merge_job" ] || fail "submit printed no job ids: '$submitted'"
  jobs_submitted+=("$array_job" "$merge_job")
  array_of[$shards]=$array_job
  merge_of[$shards]=$merge_job
  log "submitted array job $array_job ($shards tasks) and merge job $merge_job"
done

if [ "$dummy" -eq 0 ]; then
  # the reference: the same run in one process, while the cluster works
  single_start=$SECONDS
  "$posecast" generate --out "$tmp/single" --frames "$frames" >"$tmp/log/single.log" 2>&1 ||
    { tail -n 20 "$tmp/log/single.log"; fail "the single run failed"; }
  log "single run: $((SECONDS - single_start)) s"
fi

wait_start=$SECONDS
while [ -n "$(squeue -h -j "$(IFS=,; echo "${jobs_submitted[*]}")" -o %i 2>/dev/null)" ]; do
  [ $((SECONDS - wait_start)) -lt "$timeout_s" ] || fail "the jobs did not finish within $timeout_s s"
  sleep 1
done
job_states() { scontrol -o show job "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | sort | uniq -c; }
for shards in $shard_counts; do
  array_states=$(job_states "${array_of[$shards]}")
  merge_state=$(job_states "${merge_of[$shards]}")
  [ "$(echo "$array_states" | awk '{print $1, $2}')" = "$shards JobState=COMPLETED" ] ||
    fail "array job ${array_of[$shards]}: $(echo "$array_states" | paste -sd' ') (expected $shards COMPLETED)"
  [ "$(echo "$merge_state" | awk '{print $2}')" = JobState=COMPLETED ] ||
    fail "merge job ${merge_of[$shards]}: $(echo "$merge_state" | paste -sd' ') (expected COMPLETED)"
done
log "every array and merge completed in $((SECONDS - wait_start)) s after the submissions"

if [ "$dummy" -eq 1 ]; then
  for shards in $shard_counts; do
    expected=$(for ((i = 0; i < shards; i++)); do echo "shard $i/$shards on $node"; done)
    [ "$(cat "$tmp/merged-$shards/all.txt" 2>/dev/null)" = "$expected" ] ||
      fail "the merged file of $shards shards is not their lines in order"
  done
  log "PASS: arrays of $shard_counts tasks and their dependent merges ran on the private" \
    "cluster ($((SECONDS - start_time)) s)"
  exit 0
fi

digests() { (cd "$1" && find . -type f -print0 | sort -z | xargs -0 -r sha256sum); }
digests "$tmp/single" >"$tmp/single.sha256"
count=$(wc -l <"$tmp/single.sha256")
[ "$count" -gt 0 ] || fail "the single run wrote no file"
for shards in $shard_counts; do
  digests "$tmp/merged-$shards" >"$tmp/merged-$shards.sha256"
  if ! diff "$tmp/single.sha256" "$tmp/merged-$shards.sha256" >"$tmp/sha256.diff"; then
    echo "----- sha256 differences (< single, > merged), first 40 lines"
    head -n 40 "$tmp/sha256.diff"
    fail "the merge of $shards shards differs from the single run in" \
      "$(sed -n 's/^[<>] [0-9a-f]*  //p' "$tmp/sha256.diff" | sort -u | wc -l) of $count files"
  fi
  log "PASS: $count files, merged from $shards Slurm shards, byte-identical to the single run"
done
log "PASS: every merge equals the single run (--frames $frames, $((SECONDS - start_time)) s)"
