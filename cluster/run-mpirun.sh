#!/bin/bash
# Runs ca-precompute on N ranks with plain mpirun (a workstation, or nodes given by a
# hostfile). Parameters by environment or flags (flags win):
#   -s SCENE   CA_SCENE    scene.json (required)
#   -o OUTPUT  CA_OUTPUT   output .h5 (required); the log goes to OUTPUT.log
#   -p PRESET  CA_PRESET   draft | default | final (default: default)
#   -n TASKS   CA_TASKS    MPI ranks (default: 2)
#   -t THREADS CA_THREADS  threads per rank (default: cores / ranks per node)
#   -H FILE    CA_HOSTFILE mpirun hostfile (optional)
#   -b BINARY  CA_PRECOMPUTE  ca-precompute binary (default: build/precompute/ca-precompute)
#   -c DIR     CA_CHECKPOINT  checkpoint folder (default: OUTPUT.checkpoint; the same command
#              after a kill resumes from it, docs/distributed.md "Checkpoints"; - for none)
#   -d         dry run: print the command, run nothing
# Extra arguments after -- go to ca-precompute (e.g. -- --bounces 5).
# Exit status: ca-precompute's (non-zero on any failure; no complete file is left then).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
scene=${CA_SCENE:-} output=${CA_OUTPUT:-} preset=${CA_PRESET:-default} tasks=${CA_TASKS:-2}
threads=${CA_THREADS:-} hostfile=${CA_HOSTFILE:-}
binary=${CA_PRECOMPUTE:-$here/../build/precompute/ca-precompute} dry=0
checkpoint=${CA_CHECKPOINT:-}
while getopts "s:o:p:n:t:H:b:c:dh" opt; do
  case $opt in
    s) scene=$OPTARG ;; o) output=$OPTARG ;; p) preset=$OPTARG ;; n) tasks=$OPTARG ;;
    t) threads=$OPTARG ;; H) hostfile=$OPTARG ;; b) binary=$OPTARG ;; d) dry=1 ;;
    c) checkpoint=$OPTARG ;;
    h) sed -n '2,17p' "$0"; exit 0 ;;
    *) exit 2 ;;
  esac
done
shift $((OPTIND - 1))
[ "${1:-}" = "--" ] && shift
[ -n "$scene" ] || { echo "run-mpirun.sh: no scene (-s or CA_SCENE)" >&2; exit 2; }
[ -n "$output" ] || { echo "run-mpirun.sh: no output (-o or CA_OUTPUT)" >&2; exit 2; }
[[ "$tasks" =~ ^[1-9][0-9]*$ ]] || { echo "run-mpirun.sh: tasks must be a positive number" >&2; exit 2; }

cmd=(mpirun -n "$tasks")
[ -n "$hostfile" ] && cmd+=(--hostfile "$hostfile")
[ "$(id -u)" = 0 ] && cmd+=(--allow-run-as-root)
cmd+=("$binary" "$scene" --preset "$preset" -o "$output" --report "$output.report.json")
[ -n "$threads" ] && cmd+=(--threads "$threads")
[ "$checkpoint" = - ] || cmd+=(--checkpoint "${checkpoint:-$output.checkpoint}")
cmd+=("$@")
log=$output.log
if [ "$dry" = 1 ]; then
  printf '%q ' "${cmd[@]}"; printf '> %q 2>&1\n' "$log"
  exit 0
fi
mkdir -p "$(dirname "$output")"
echo "log: $log"
"${cmd[@]}" > "$log" 2>&1 || { status=$?; tail -n 20 "$log" >&2; echo "run-mpirun.sh: precompute failed ($status), see $log" >&2; exit "$status"; }
tail -n 12 "$log"
