#!/bin/bash
# CTest driver: cluster/ca-precompute.slurm submitted to a live, private, single-node Slurm.
#   slurm_live_test.sh CA_PRECOMPUTE H5DIFF SCENE WORKDIR [LAUNCHER]
# Starts munged (own key), slurmctld and slurmd as root from a generated slurm.conf in a
# fresh temporary directory (own ports, state, spool, pid and log files), then
#   1. sbatch --wait with 2 tasks, preset draft, on SCENE: the file equals a one-process run
#      (h5diff, the report's timings aside) and its report lists 2 ranks;
#   2. sbatch --wait on a bad scene: non-zero, the log says why, no output file is left;
#   3. the time-limit signal (USR1 to the batch shell, as --signal=B:USR1@180 sends it) with
#      no requeue left (CA_MAX_REQUEUES=0): the ranks stop, the job fails saying the
#      checkpoint is kept, no output; the same job submitted again resumes from the kept
#      blocks and equals the one-process run.
# Every daemon it started is stopped by pid on any exit, and checked to be gone.
# LAUNCHER (srun or mpirun, default srun) is the batch script's CA_LAUNCHER.
# Exit: 0 passed, 1 failed, 77 skipped (Slurm cannot run here; the reason is printed).
set -u
precompute=$1 h5diff=$2 scene=$3 work=$4 launcher=${5:-srun}
job_script=$(cd "$(dirname "$0")/../../cluster" && pwd)/ca-precompute.slurm
readonly skip_code=77 start_limit_s=30 job_limit_s=60

fail() { echo "FAIL: $*" >&2; exit 1; }
skip() { echo "SKIPPED: $*" >&2; exit "$skip_code"; }

for tool in munged munge unmunge slurmctld slurmd slurmstepd sbatch sinfo scontrol scancel \
            "$launcher" python3 timeout hostname; do
  command -v "$tool" > /dev/null || skip "$tool is not installed (setup.sh installs it)"
done
[ "$(id -u)" = 0 ] || skip "a private slurmctld/slurmd must run as root (uid $(id -u))"
[ -x "$precompute" ] || fail "no ca-precompute at $precompute"

rm -rf "$work"
mkdir -p "$work/ok" "$work/bad" || fail "cannot make $work"
work=$(cd "$work" && pwd)
# Short, so that the munge socket's path fits a sockaddr_un (108 bytes).
tmp=${TMPDIR:-/tmp}
((${#tmp} < 60)) || tmp=/tmp
run_dir=$(mktemp -d "$tmp/ca-slurm.XXXXXX") || fail "no temporary directory"
chmod 0711 "$run_dir"  # munged wants its socket directory searchable by all
# Every process this test starts carries this variable, so leftovers (slurmstepd, job
# tasks) are found by pid through /proc, and nothing outside the test is ever touched.
tag="CA_SLURM_LIVE_TEST=$run_dir"
daemons=()  # "name:pid", in start order

alive() {  # a pid that exists and is not a zombie
  local stat
  stat=$(cat "/proc/$1/stat" 2> /dev/null) || return 1
  stat=${stat##*) }
  [ "${stat:0:1}" != Z ]
}

tagged_pids() {
  local file pid
  grep -lzxF "$tag" /proc/[0-9]*/environ 2> /dev/null | while read -r file; do
    pid=${file#/proc/} pid=${pid%/environ}
    [ "$pid" != $$ ] && echo "$pid"
  done
}

stop_pid() {  # TERM, up to 10 s, then KILL
  local pid=$1 i
  alive "$pid" || return 0
  kill -TERM "$pid" 2> /dev/null
  for i in $(seq 100); do alive "$pid" || return 0; sleep 0.1; done
  kill -KILL "$pid" 2> /dev/null
  for i in $(seq 20); do alive "$pid" || return 0; sleep 0.1; done
}

cleanup() {
  local rc=$? i pid entry log left=()
  trap - EXIT INT TERM
  exec 1>&3 2>&4  # a signal may arrive inside a redirected command
  if [ -f "$run_dir/slurm.conf" ] && alive "${ctld_pid:-0}"; then
    timeout 10 scancel --partition=ca-test > /dev/null 2>&1
  fi
  # slurmd, slurmctld (it stops its slurmscriptd), last munged (the others talk through
  # it); then whatever they left (a slurmstepd, a job's tasks).
  for ((i = ${#daemons[@]} - 1; i >= 0; i--)); do
    pid=${daemons[i]#*:}
    stop_pid "$pid"
    wait "$pid" 2> /dev/null
  done
  for pid in $(tagged_pids); do stop_pid "$pid"; done
  for entry in "${daemons[@]}" $(tagged_pids | sed 's/^/leftover:/'); do
    alive "${entry#*:}" && left+=("$entry")
  done
  if ((${#left[@]})); then
    echo "FAIL: still running after the test: ${left[*]}" >&2
    rc=1
  else
    echo "stopped: ${daemons[*]:-nothing was started}"
  fi
  mkdir -p "$work/daemons" && cp "$run_dir"/*.log "$run_dir"/slurm.conf "$work/daemons/" 2> /dev/null
  if [ "$rc" -ne 0 ] && [ "$rc" -ne "$skip_code" ]; then
    for log in "$work"/daemons/*.log; do
      [ -f "$log" ] && { echo "--- tail of $log"; tail -n 15 "$log"; }
    done
  fi
  rm -rf "$run_dir"
  exit "$rc"
}
exec 3>&1 4>&2
trap cleanup EXIT
trap 'exit 1' INT TERM

start_daemon() {  # NAME COMMAND...: a daemon in its foreground mode, in the background
  local name=$1
  shift
  env "$tag" "$@" > "$run_dir/$name.out.log" 2>&1 &
  started_pid=$!
  daemons+=("$name:$started_pid")
}

node_state() {
  [ -f "$run_dir/slurm.conf" ] && timeout 5 sinfo -h -N -o '%N %t %E' 2>&1 | tr '\n' ' '
}

# wait_until SECONDS PID WHAT COMMAND...: COMMAND succeeds in time, or skip (PID died or slow).
wait_until() {
  local limit=$1 pid=$2 what=$3 deadline
  shift 3
  deadline=$((SECONDS + limit))
  until "$@" > /dev/null 2>&1; do
    alive "$pid" || skip "$what: the daemon exited ($(tail -n 3 "$run_dir"/*.log | tr '\n' ' '))"
    ((SECONDS < deadline)) || skip "$what: not within $limit s (sinfo: $(node_state))"
    sleep 0.2
  done
}

# Twelve consecutive ports that nothing here uses now: slurmctld, slurmd, srun's range.
used_ports() {
  local file _ local_address _rest
  for file in /proc/net/tcp /proc/net/tcp6; do
    [ -r "$file" ] || continue
    while read -r _ local_address _rest; do
      [[ "$local_address" == *:* ]] && echo $((16#${local_address##*:}))
    done < "$file"
  done
}
pick_base_port() {
  local used base p ok
  used=" $(used_ports | tr '\n' ' ') "
  for _ in $(seq 50); do
    base=$((20000 + RANDOM % 40000)) ok=1
    for ((p = base; p < base + 12; p++)); do
      [[ "$used" == *" $p "* ]] && ok=0
    done
    ((ok)) && { echo "$base"; return; }
  done
  return 1
}

# The reference: one process, no Slurm, started now to overlap the daemons' start-up.
env "$tag" "$precompute" "$scene" --preset draft -q -o "$work/one.h5" > "$work/one.log" 2>&1 &
reference_pid=$!

# munged with its own key, socket, pid, seed and log.
head -c 1024 /dev/urandom > "$run_dir/munge.key" && chmod 0600 "$run_dir/munge.key"
socket=$run_dir/munge.socket
start_daemon munged munged --foreground --socket="$socket" --key-file="$run_dir/munge.key" \
  --pid-file="$run_dir/munged.pid" --log-file="$run_dir/munged.log" \
  --seed-file="$run_dir/munged.seed"
munged_pid=$started_pid
wait_until 10 "$munged_pid" "munged" bash -c "munge -n -S '$socket' | unmunge -S '$socket'"

# slurm.conf: this machine's cores and memory as slurmd -C sees them, private everything.
node=$(hostname -s)
hardware=$(slurmd -C 2> /dev/null | head -n 1)
[[ "$hardware" == NodeName=*CPUs=*RealMemory=* ]] || skip "slurmd -C printed '$hardware'"
memory_mb=${hardware##*RealMemory=}
memory_mb=${memory_mb%% *}
hardware=${hardware#NodeName=* }
hardware=${hardware/RealMemory=$memory_mb/RealMemory=$((memory_mb * 9 / 10))}
base_port=$(pick_base_port) || skip "no free TCP ports found"
export SLURM_CONF=$run_dir/slurm.conf
mkdir -p "$run_dir/state" "$run_dir/spool"
cat > "$SLURM_CONF" << EOF
ClusterName=ca-live-test
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$base_port
SlurmdPort=$((base_port + 1))
SrunPortRange=$((base_port + 2))-$((base_port + 11))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$run_dir/state
SlurmdSpoolDir=$run_dir/spool
SlurmctldPidFile=$run_dir/slurmctld.pid
SlurmdPidFile=$run_dir/slurmd.pid
SlurmctldLogFile=$run_dir/slurmctld.log
SlurmdLogFile=$run_dir/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/builtin
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MailProg=/bin/true
ReturnToService=2
MinJobAge=5
KillWait=5
NodeName=$node NodeAddr=127.0.0.1 $hardware State=UNKNOWN
PartitionName=ca-test Nodes=$node Default=YES MaxTime=10 State=UP
EOF

start_daemon ctld slurmctld -D -f "$SLURM_CONF"
ctld_pid=$started_pid
wait_until "$start_limit_s" "$ctld_pid" "slurmctld" scontrol ping
start_daemon slurmd slurmd -D -f "$SLURM_CONF" -N "$node"
node_idle() { [ "$(sinfo -h -N -n "$node" -o %t 2> /dev/null)" = idle ]; }
wait_until "$start_limit_s" "$started_pid" "node $node idle" node_idle
echo "slurm up in $SECONDS s: node $node, ports $base_port-$((base_port + 11)), $run_dir"

cpus=${hardware#*CPUs=} cpus=${cpus%% *}
# The script's time-limit warning (--signal=B:USR1@180) would come at once in a 2-minute job:
# a lead time of 5 s; part 3 sends the warning itself.
request=(--ntasks=2 --cpus-per-task=1 --mem-per-cpu=512M --time=2 --signal=B:USR1@5)
((cpus >= 2)) || request+=(--overcommit)  # 2 tasks on a 1-CPU node
# submit NAME SCENE: sbatch --wait on the batch script; its status is the job's.
submit() {
  local dir=$work/$1
  (cd "$dir" && env "$tag" CA_PRECOMPUTE="$precompute" CA_LAUNCHER="$launcher" \
    CA_MAX_REQUEUES="${max_requeues:-5}" \
    timeout "$job_limit_s" sbatch --wait --parsable --job-name="ca-$1" \
      "${request[@]}" --output="$dir/slurm-%j.out" "$job_script" "$2" "$dir/model.h5" draft)
}

# 1. The real job on 2 tasks equals the one-process run.
started=$SECONDS
submit ok "$scene" > "$work/ok/sbatch.log" 2>&1 &
wait $!  # in the background, so that a signal stops the test at once
rc=$?
echo "job ok: sbatch --wait status $rc after $((SECONDS - started)) s"
cat "$work/ok/slurm-"*.out 2> /dev/null
[ "$rc" -eq 0 ] || { cat "$work/ok/sbatch.log" "$work/ok/model.h5.log"; fail "the job failed ($rc)"; }
[ -f "$work/ok/model.h5.log" ] || fail "no log next to the output"
grep -q "^job [0-9]*: " "$work/ok/model.h5.log" || fail "the log does not name the job"
ranks=$(python3 -c 'import json, sys; print(len(json.load(open(sys.argv[1]))["ranks"]))' \
  "$work/ok/model.h5.report.json") || fail "no report with ranks"
[ "$ranks" = 2 ] || fail "the job ran $ranks ranks, not 2"
wait "$reference_pid" || { cat "$work/one.log"; fail "the one-process run failed"; }
"$h5diff" --exclude-path /provenance/report "$work/ok/model.h5" "$work/one.h5" \
  > "$work/ok/diff.log" 2>&1 || { cat "$work/ok/diff.log"; fail "job and one-process files differ"; }
echo "job on 2 ranks equals the one-process run"

# 2. A bad scene: the job fails, the log says why, and nothing that looks complete is left.
echo '{ "geometry": ' > "$work/bad/bad.json"
started=$SECONDS
submit bad "$work/bad/bad.json" > "$work/bad/sbatch.log" 2>&1 &
wait $!
rc=$?
echo "job bad: sbatch --wait status $rc after $((SECONDS - started)) s"
cat "$work/bad/slurm-"*.out 2> /dev/null
if [ "$rc" -eq 0 ] || [ "$rc" -eq 124 ]; then fail "sbatch --wait reported $rc for a bad scene"; fi
grep -q "^ca-precompute: .*bad\.json" "$work/bad/model.h5.log" ||
  { cat "$work/bad/model.h5.log"; fail "the log does not say why the job failed"; }
grep -q "precompute failed" "$work/bad/slurm-"*.out || fail "the job output does not report the failure"
if [ -e "$work/bad/model.h5" ] || compgen -G "$work/bad/model.h5.tmp*" > /dev/null; then fail "an output file was left"; fi
echo "bad scene: job failed ($rc), log says why, no output file"

# 3. The time-limit signal without a requeue left, then the same job again.
mkdir -p "$work/limit" || fail "cannot make $work/limit"
max_requeues=0
started=$SECONDS
submit limit "$scene" > "$work/limit/sbatch.log" 2>&1 &
submit_pid=$!
kept() { compgen -G "$work/limit/model.h5.checkpoint/direct-*.ckpt" | wc -l; }
while [ "$(kept)" -lt 4 ]; do
  kill -0 "$submit_pid" 2> /dev/null || fail "the job ended before 4 blocks were kept"
  ((SECONDS - started < job_limit_s)) || fail "no 4 blocks kept after $job_limit_s s"
  sleep 0.05
done
job=$(head -n 1 "$work/limit/sbatch.log")
[[ "$job" =~ ^[0-9]+$ ]] || fail "no job id from sbatch --parsable: '$job'"
timeout 10 scancel --batch --signal=USR1 "$job" || fail "scancel --signal=USR1 failed"
wait "$submit_pid"
rc=$?
echo "job limit: signalled at $(kept) blocks, sbatch --wait status $rc after $((SECONDS - started)) s"
[ "$rc" -ne 0 ] || fail "the signalled job did not fail (no requeue was left)"
grep -q "stopped by SIG\(TERM\|USR1\)" "$work/limit/model.h5.log" ||
  { cat "$work/limit/model.h5.log"; fail "the ranks did not stop on SIGTERM"; }
grep -q "time limit near after 0 requeues; .*checkpoint is kept" "$work/limit/model.h5.log" ||
  { cat "$work/limit/model.h5.log"; fail "the job does not say that the checkpoint is kept"; }
if [ -e "$work/limit/model.h5" ] || compgen -G "$work/limit/model.h5.tmp*" > /dev/null; then
  fail "an output file was left"
fi
left=$(kept)
started=$SECONDS
submit limit "$scene" > "$work/limit/sbatch2.log" 2>&1 &
wait $!
rc=$?
echo "job limit again: sbatch --wait status $rc after $((SECONDS - started)) s"
[ "$rc" -eq 0 ] || { cat "$work/limit/model.h5.log"; fail "the resumed job failed ($rc)"; }
grep -q "direct light: [1-9][0-9]* of [0-9]* blocks from the checkpoint" "$work/limit/model.h5.log" ||
  { cat "$work/limit/model.h5.log"; fail "the resumed job took none of the $left kept blocks"; }
"$h5diff" --exclude-path /provenance/report "$work/limit/model.h5" "$work/one.h5" \
  > "$work/limit/diff.log" 2>&1 || { cat "$work/limit/diff.log"; fail "resumed job and one-process files differ"; }
[ ! -e "$work/limit/model.h5.checkpoint" ] || fail "the checkpoint was not removed"
echo "time-limit signal: ranks stopped, checkpoint kept; submitted again: resumed, equals the one-process run"
