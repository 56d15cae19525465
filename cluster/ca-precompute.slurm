#!/bin/bash
# Slurm job for a distributed precompute. Scene, output and preset are arguments or
# environment; tasks, threads, memory and time are sbatch options (they override the
# #SBATCH defaults below):
#   sbatch --ntasks=8 --cpus-per-task=4 --mem-per-cpu=2G --time=02:00:00 \
#     cluster/ca-precompute.slurm SCENE OUTPUT [PRESET] [-- extra ca-precompute flags]
#   CA_SCENE=/path/scene.json CA_OUTPUT=/path/out.h5 CA_PRESET=final sbatch ... ca-precompute.slurm
# Size the request with cluster/README.md. The log is OUTPUT.log (beside the output), the
# report OUTPUT.report.json. A failed precompute fails the job (non-zero) and leaves no
# temporary (OUTPUT.tmp.PID.RANDOM); OUTPUT itself is only ever written complete (temporary
# file, then rename).
# Time limit: the job keeps the stages it computed in OUTPUT.checkpoint (ca-precompute
# --checkpoint; CA_CHECKPOINT names another folder, on a file system every node sees, or
# - for none). Slurm signals the batch shell (USR1) 3 minutes before the limit: the script
# stops the ranks (SIGTERM: they keep what is complete and exit), then requeues the job,
# which runs this script again with the same command and resumes. At most CA_MAX_REQUEUES (default 5)
# requeues; the folder is removed once OUTPUT is written. Needs a cluster that allows
# requeueing (JobRequeue=1, the default).
# CA_PRECOMPUTE: the binary (default: ca-precompute on PATH).
# CA_LAUNCHER=mpirun: mpirun instead of srun (a cluster whose srun has no PMIx).
# CA_SRUN_MPI: srun's --mpi plugin (default pmix, which Open MPI needs; e.g. pmix_v4,
#   pmi2 where the site says so).
#SBATCH --job-name=ca-precompute
#SBATCH --ntasks=4
#SBATCH --cpus-per-task=4
#SBATCH --mem-per-cpu=2G
#SBATCH --time=04:00:00
#SBATCH --output=ca-precompute-%j.out
#SBATCH --open-mode=append
#SBATCH --requeue
#SBATCH --signal=B:USR1@180
set -euo pipefail
scene=${1:-${CA_SCENE:-}}
output=${2:-${CA_OUTPUT:-}}
preset=${3:-${CA_PRESET:-default}}
shift $(( $# < 3 ? $# : 3 ))
[ "${1:-}" = "--" ] && shift
binary=${CA_PRECOMPUTE:-ca-precompute}
[ -n "$scene" ] || { echo "ca-precompute.slurm: no scene (argument 1 or CA_SCENE)" >&2; exit 2; }
[ -n "$output" ] || { echo "ca-precompute.slurm: no output (argument 2 or CA_OUTPUT)" >&2; exit 2; }
threads=${SLURM_CPUS_PER_TASK:-1}
export OMP_NUM_THREADS=$threads
checkpoint=${CA_CHECKPOINT:-$output.checkpoint}
max_requeues=${CA_MAX_REQUEUES:-5}
args=("$binary" "$scene" --preset "$preset" -o "$output" --report "$output.report.json"
      --threads "$threads")
[ "$checkpoint" = - ] || args+=(--checkpoint "$checkpoint")
args+=("$@")
if [ "${CA_LAUNCHER:-srun}" = mpirun ]; then
  launch=(mpirun -n "${SLURM_NTASKS:-1}")
else
  launch=(srun --mpi="${CA_SRUN_MPI:-pmix}" --ntasks="${SLURM_NTASKS:-1}"
          --cpus-per-task="$threads" --kill-on-bad-exit=1)
fi
log=$output.log
mkdir -p "$(dirname "$output")"
# A rank killed mid-write (time limit, scancel, a crash) may leave its temporary
# OUTPUT.tmp.PID.RANDOM: a failed job removes the temporaries of OUTPUT (so do not run two jobs
# for the same OUTPUT at once).
trap 'status=$?; [ "$status" -eq 0 ] || rm -f "$output".tmp.*; exit "$status"' EXIT
trap 'exit 143' TERM
# Near the time limit: stop the ranks (they keep what is complete), then requeue.
near_limit=0 step=""
stop_ranks() {
  near_limit=1
  if [ "${CA_LAUNCHER:-srun}" = mpirun ] || [ -z "${SLURM_JOB_ID:-}" ]; then
    kill -TERM "$step" 2> /dev/null || true  # mpirun forwards it to the ranks
  else
    scancel --signal=TERM "$SLURM_JOB_ID" || true  # every step's tasks, not this shell
  fi
}
trap stop_ranks USR1
restarts=${SLURM_RESTART_COUNT:-0}
# A first start begins the log; a requeued one adds to it.
if [ "$restarts" -eq 0 ]; then
  : > "$log"
else
  echo "requeued $restarts time(s): resuming from $checkpoint" | tee -a "$log"
fi
echo "job ${SLURM_JOB_ID:-?}: ${launch[*]} ${args[*]}" | tee -a "$log"
status=0
"${launch[@]}" "${args[@]}" >> "$log" 2>&1 &
step=$!
# wait returns early when a trapped signal arrives; wait again until the step has ended.
while :; do
  wait "$step" && status=0 || status=$?
  kill -0 "$step" 2> /dev/null || break
done
if [ "$near_limit" = 1 ] && [ "$status" -ne 0 ]; then
  if [ "$restarts" -lt "$max_requeues" ] && [ -n "${SLURM_JOB_ID:-}" ]; then
    echo "ca-precompute.slurm: time limit near; requeued to resume from $checkpoint" |
      tee -a "$log" >&2
    scontrol requeue "$SLURM_JOB_ID"
    exit 0
  fi
  echo "ca-precompute.slurm: time limit near after $restarts requeues; $checkpoint is kept:" \
       "submit the same job again to resume" | tee -a "$log" >&2
fi
if [ "$status" -ne 0 ]; then
  tail -n 20 "$log" >&2
  echo "ca-precompute.slurm: precompute failed (status $status), see $log" >&2
  [ -e "$output" ] && echo "ca-precompute.slurm: $output is from an earlier run" >&2
  exit "$status"
fi
tail -n 12 "$log"
