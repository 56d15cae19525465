#!/bin/bash
# CTest driver for ca-precompute --checkpoint (docs/distributed.md, "Checkpoints"): runs killed
# in the middle of a ray stage resume and write the same datasets as an uninterrupted run.
#   single MPIEXEC CA_PRECOMPUTE H5DIFF SCENE WORKDIR
#       SIGTERM in the direct light: exit 143 with a message, no output; resumed: identical.
#       SIGKILL in the form-factor rows: no output; resumed: identical, kept blocks reused.
#       A checkpoint of other settings is refused (exit 1, message, no output).
#   bounces MPIEXEC CA_PRECOMPUTE H5DIFF SCENE WORKDIR
#       With symbolic bounces: SIGTERM without --checkpoint: exit 143 with a message, no
#       output. SIGKILL after a bounce was kept, before the last: no output; resumed: the
#       kept bounces are read, identical.
#   rank MPIEXEC CA_PRECOMPUTE H5DIFF SCENE WORKDIR
#       2 ranks, rank 1 killed (SIGKILL) mid-run: the job fails with mpirun's message naming
#       rank 1, no output; resumed on 2 ranks: identical to 1 rank.
set -u
mode=$1 mpiexec=$2 precompute=$3 h5diff=$4 scene=$5 work=$6
fail() { echo "FAIL: $*" >&2; exit 1; }
# Small blocks and one thread, so that a stage spans many blocks and can be caught mid-way.
common=(--preset draft --patch-size 0.5 --checkpoint-block 8)
flags=("${common[@]}" --rays 1024)
rm -rf "$work" && mkdir -p "$work" || fail "cannot make $work"

reference() {
  "$precompute" "$scene" "${flags[@]}" --threads 1 -q -o "$work/reference.h5" \
    > "$work/reference.log" 2>&1 || { cat "$work/reference.log"; fail "reference run failed"; }
}
# blocks STAGE: how many blocks of STAGE the checkpoint keeps.
blocks() { compgen -G "$work/ckpt/$1-*.ckpt" | wc -l; }
# wait_for STAGE N PID: until N blocks of STAGE are kept (fails if PID ends first).
wait_for() {
  while [ "$(blocks "$1")" -lt "$2" ]; do
    kill -0 "$3" 2> /dev/null || fail "the run ended before $2 blocks of $1 were kept"
    sleep 0.01
  done
}
no_output() {
  [ ! -e "$work/out.h5" ] && ! compgen -G "$work/out.h5.tmp*" > /dev/null ||
    fail "an output file was left after the kill"
}
same_as_reference() {
  "$h5diff" --exclude-path /provenance/report "$work/reference.h5" "$work/out.h5" \
    > "$work/diff.log" 2>&1 || { cat "$work/diff.log"; fail "resumed file differs: $1"; }
  [ ! -e "$work/ckpt" ] || fail "the checkpoint was not removed after the output was written"
}

# Runs "${run[@]}" to the end; its log must match $1 (what it took from the checkpoint, $2 if not)
# and its file must be the reference's ($3 names the case).
resume_to_reference() {
  "${run[@]}" > "$work/resume.log" 2>&1 || { cat "$work/resume.log"; fail "resumed run failed"; }
  grep -q "$1" "$work/resume.log" || { cat "$work/resume.log"; fail "$2"; }
  same_as_reference "$3"
}

case "$mode" in
single)
  reference
  run=("$precompute" "$scene" "${flags[@]}" --threads 1 --checkpoint "$work/ckpt" -o "$work/out.h5")
  # 1. SIGTERM during the direct light.
  "${run[@]}" > "$work/term.log" 2>&1 &
  pid=$!
  wait_for direct-patches 5 $pid
  kill -TERM $pid
  wait $pid
  rc=$?
  cat "$work/term.log"
  [ "$rc" -eq 143 ] || fail "exit $rc after SIGTERM, not 143"
  grep -q "stopped by SIGTERM.*kept in $work/ckpt.*run the same command again" "$work/term.log" ||
    fail "no stop message"
  no_output
  kept=$(blocks direct-patches)
  echo "SIGTERM: $kept direct-light blocks kept"

  # 2. A checkpoint of other settings is refused, and left as it is.
  "$precompute" "$scene" "${common[@]}" --rays 512 --checkpoint "$work/ckpt" -o "$work/out.h5" \
    > "$work/other.log" 2>&1
  rc=$?
  cat "$work/other.log"
  [ "$rc" -eq 1 ] || fail "exit $rc for a checkpoint of other settings, not 1"
  grep -q "a checkpoint of other inputs (rays 1024 kept, 512 now)" "$work/other.log" ||
    fail "the refusal does not say what differs"
  [ "$(blocks direct-patches)" -eq "$kept" ] || fail "the refused run changed the checkpoint"
  no_output

  # 3. Resumed, then SIGKILL during the form-factor rows.
  "${run[@]}" > "$work/kill.log" 2>&1 &
  pid=$!
  wait_for rows-patches 5 $pid
  kill -KILL $pid
  wait $pid
  rc=$?
  [ "$rc" -eq 137 ] || fail "exit $rc after SIGKILL, not 137"
  grep -q "direct light: $kept of [0-9]* blocks from the checkpoint" "$work/kill.log" ||
    { cat "$work/kill.log"; fail "the resumed run did not take the $kept kept blocks"; }
  no_output
  echo "SIGKILL: $(blocks rows-patches) form-factor blocks kept"

  # 4. Resumed to the end.
  resume_to_reference "form factors: [1-9][0-9]* of [0-9]* blocks from the checkpoint" \
    "the resumed run did not take the kept rows" "killed twice"
  echo "resumed after SIGTERM and SIGKILL: identical datasets"
  ;;
bounces)
  # Bounces 1..6 formed in the exchange (2..6 stored), each one a kept block.
  flags=("${common[@]}" --rays 64 --bounces 6 --exact-bounces 1)
  reference
  # 1. SIGTERM without a checkpoint, once the run has started.
  "$precompute" "$scene" "${flags[@]}" --threads 1 -o "$work/out.h5" > "$work/term.log" 2>&1 &
  pid=$!
  until grep -q "^patches:" "$work/term.log"; do
    kill -0 $pid 2> /dev/null || fail "the run ended before it started"
    sleep 0.01
  done
  kill -TERM $pid
  wait $pid
  rc=$?
  cat "$work/term.log"
  [ "$rc" -eq 143 ] || fail "exit $rc after SIGTERM without a checkpoint, not 143"
  grep -q "stopped by SIGTERM; no file written" "$work/term.log" || fail "no stop message"
  no_output

  # 2. SIGKILL between the first kept bounce and the last (a few tries: the bounces are quick).
  run=("$precompute" "$scene" "${flags[@]}" --threads 1 --checkpoint "$work/ckpt" -o "$work/out.h5")
  caught=""
  for try in 1 2 3 4 5; do
    rm -rf "$work/ckpt"
    "${run[@]}" > "$work/kill.log" 2>&1 &
    pid=$!
    wait_for bounce-2 1 $pid
    kill -STOP $pid
    kept=$(compgen -G "$work/ckpt/bounce-*.ckpt" | wc -l)
    kill -KILL $pid
    wait $pid
    if [ "$kept" -lt 6 ] && [ ! -e "$work/out.h5" ]; then caught=$kept; break; fi
    rm -f "$work/out.h5"
  done
  [ -n "$caught" ] || fail "5 tries, none killed before the last bounce"
  no_output
  echo "SIGKILL in the exchange: $caught bounces kept"

  # 3. Resumed: the kept bounces are read.
  resume_to_reference "exchange: bounces 1..$caught from the checkpoint" \
    "the resumed run did not take the $caught kept bounces" "killed in the bounces"
  echo "resumed after a kill in the exchange: identical datasets"
  ;;
rank)
  reference
  "$mpiexec" -n 2 --oversubscribe "$precompute" "$scene" "${flags[@]}" --threads 1 \
    --checkpoint "$work/ckpt" -o "$work/out.h5" > "$work/rank.log" 2>&1 &
  pid=$!
  wait_for direct-patches 5 $pid
  # Rank 1 is the launched process whose environment says so.
  victim=""
  for child in $(pgrep -P $pid); do
    tr '\0' '\n' < /proc/"$child"/environ 2> /dev/null | grep -qx OMPI_COMM_WORLD_RANK=1 &&
      victim=$child
  done
  [ -n "$victim" ] || fail "rank 1 not found among the children of mpirun"
  kill -KILL "$victim"
  wait $pid
  rc=$?
  cat "$work/rank.log"
  [ "$rc" -ne 0 ] || fail "exit 0 with a rank killed"
  grep -qi "rank 1" "$work/rank.log" || fail "the message does not name rank 1"
  no_output
  echo "rank 1 killed: exit $rc, $(blocks direct-patches) blocks kept"
  "$mpiexec" -n 2 --oversubscribe "$precompute" "$scene" "${flags[@]}" --threads 1 \
    --checkpoint "$work/ckpt" -o "$work/out.h5" > "$work/resume.log" 2>&1 ||
    { cat "$work/resume.log"; fail "resumed 2-rank run failed"; }
  grep -q "blocks from the checkpoint" "$work/resume.log" ||
    { cat "$work/resume.log"; fail "the resumed run took no kept block"; }
  same_as_reference "2 ranks, rank 1 killed"
  echo "resumed on 2 ranks: identical to 1 rank"
  ;;
*)
  fail "unknown mode $mode"
  ;;
esac
