#!/usr/bin/env bash
# Builds the libFuzzer targets with clang-14 (ASan + UBSan, build-fuzz/) and runs each for a
# given time. The committed corpus seeds each run; what the run adds stays in
# build-fuzz/corpus/NAME; a crash is written to fuzz/crashes/NAME/ (commit it: CTest replays
# it through replay-NAME in every build, fuzz_replay.NAME).
# Usage: fuzz/run.sh [SECONDS_PER_TARGET (default 60)] [TARGET ...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
targets=("$@")
((${#targets[@]})) || targets=(obj scene variant model_file projector_calibration calibration_points viewer_script)
launcher=()
[ -n "${CCACHE_DIR:-}" ] && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCA_FUZZ=ON -DCA_BUILD_BENCH=OFF \
  -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14 "${launcher[@]}" > /dev/null
cmake --build build-fuzz --parallel "$(nproc)" --target "${targets[@]/#/fuzz-}"
status=0
for t in "${targets[@]}"; do
  corpus=build-fuzz/corpus/$t
  mkdir -p "$corpus" "fuzz/crashes/$t"
  cp -n fuzz/corpus/"$t"/* "$corpus"/ 2> /dev/null || true
  echo "== fuzz-$t for $seconds s"
  log=build-fuzz/fuzz-$t.log
  if ! ASAN_OPTIONS=detect_leaks=0 build-fuzz/fuzz/fuzz-"$t" "$corpus" -max_total_time="$seconds" \
      -timeout=10 -rss_limit_mb=2048 -max_len=65536 -artifact_prefix="fuzz/crashes/$t/" \
      -print_final_stats=1 > "$log" 2>&1; then
    status=1
  fi
  tail -n 25 "$log"
  # The last status line (executions, cov:, corp:) and the corpus kept.
  grep -E '^#[0-9]+' "$log" | tail -n 1
  echo "corpus: $(find "$corpus" -type f | wc -l) inputs in $corpus (full log: $log)"
done
exit $status
