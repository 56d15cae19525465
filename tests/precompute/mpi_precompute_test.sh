#!/bin/bash
# CTest driver for the distributed ca-precompute (docs/distributed.md).
#   identical MPIEXEC CA_PRECOMPUTE H5DIFF SCENE WORKDIR [RANKS [FLAGS...]]
#       -n RANKS (default 2) and -n 1 write the same datasets (the report's timings aside);
#       FLAGS go to both runs after --preset draft.
#   bad-scene MPIEXEC CA_PRECOMPUTE WORKDIR
#       a bad scene under -n 2: non-zero exit, one message, no output file.
set -u
mode=$1
shift
fail() { echo "FAIL: $*" >&2; exit 1; }

case "$mode" in
identical)
  mpiexec=$1 precompute=$2 h5diff=$3 scene=$4 work=$5 ranks=${6:-2}
  shift $(($# < 6 ? $# : 6))
  rm -rf "$work" && mkdir -p "$work" || fail "cannot make $work"
  "$mpiexec" -n "$ranks" --oversubscribe "$precompute" "$scene" --preset draft "$@" -q \
    -o "$work/A.h5" > "$work/A.log" 2>&1 || { cat "$work/A.log"; fail "-n $ranks run failed"; }
  "$mpiexec" -n 1 "$precompute" "$scene" --preset draft "$@" -q -o "$work/B.h5" \
    > "$work/B.log" 2>&1 || { cat "$work/B.log"; fail "-n 1 run failed"; }
  # The report holds run times and per-rank memory; everything else must match exactly.
  "$h5diff" --exclude-path /provenance/report "$work/A.h5" "$work/B.h5" > "$work/diff.log" 2>&1 ||
    { cat "$work/diff.log"; fail "-n $ranks and -n 1 files differ"; }
  echo "identical datasets"
  ;;
bad-scene)
  mpiexec=$1 precompute=$2 work=$3
  rm -rf "$work" && mkdir -p "$work" || fail "cannot make $work"
  echo '{ "geometry": ' > "$work/bad.json"
  "$mpiexec" -n 2 --oversubscribe "$precompute" "$work/bad.json" --preset draft -o "$work/out.h5" \
    > "$work/out.log" 2>&1
  rc=$?
  cat "$work/out.log"
  [ "$rc" -ne 0 ] || fail "exit code 0 for a bad scene"
  n=$(grep -c "^ca-precompute: " "$work/out.log")
  [ "$n" -eq 1 ] || fail "$n messages instead of one"
  [ ! -e "$work/out.h5" ] && ! compgen -G "$work/out.h5.tmp*" > /dev/null || fail "an output file was left"
  echo "one message, exit $rc, no file"
  ;;
*)
  fail "unknown mode $mode"
  ;;
esac
