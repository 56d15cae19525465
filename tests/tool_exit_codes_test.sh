#!/usr/bin/env bash
# One way out of every tool: --help exits 0 with the help on stdout; an unknown flag and bad
# input exit 1 with one message that starts with the tool's name.
# Usage: tool_exit_codes_test.sh NAME EXECUTABLE WORK_DIR [--bogus-alone] [BAD INPUT ARGS...]
# The bogus flag is given with the bad-input arguments (so that required flags are there and
# the flag itself is what is wrong), or alone with --bogus-alone (for bad input that CLI11
# itself refuses while parsing).
# In the bad-input arguments @BAD_H5@ is a file that is not HDF5 and @BAD_JSON@ a scene.json
# that is not JSON (both written into WORK_DIR).
set -uo pipefail
name=$1 exe=$2 work=$3
shift 3
alone=0
if [[ ${1:-} == --bogus-alone ]]; then
  alone=1
  shift
fi
mkdir -p "$work"
printf 'not an HDF5 file\n' > "$work/bad.h5"
printf '{"geometry": "room.obj",\n "materials": [\n' > "$work/bad.json"
bad=()
for a in "$@"; do
  a=${a//@BAD_H5@/$work/bad.h5}
  bad+=("${a//@BAD_JSON@/$work/bad.json}")
done
failures=0

# expect CASE CODE STREAM(stdout|stderr) REGEX -- ARGS...
expect() {
  local label=$1 want=$2 stream=$3 regex=$4
  shift 5
  timeout 60 "$exe" "$@" > "$work/out" 2> "$work/err" < /dev/null
  local got=$?
  local file=$work/err
  [[ $stream == stdout ]] && file=$work/out
  local text
  text=$(cat "$file")
  if [[ $got != "$want" ]]; then
    echo "FAIL $name $label: exit $got, expected $want; stderr: $(head -c 400 "$work/err")"
    failures=$((failures + 1))
  elif ! grep -qE -- "$regex" <<< "$text"; then
    echo "FAIL $name $label: $stream does not match /$regex/: $(head -c 400 "$file")"
    failures=$((failures + 1))
  else
    echo "ok   $name $label: exit $got"
  fi
}

expect help 0 stdout '(Usage|OPTIONS|Options)' -- --help
if ((alone)); then
  expect bogus-flag 1 stderr "^$name: .*--bogus" -- --bogus
else
  expect bogus-flag 1 stderr "^$name: .*--bogus" -- "${bad[@]}" --bogus
fi
if ((${#bad[@]})); then
  expect bad-input 1 stderr "^$name: " -- "${bad[@]}"
  # one message: a single line that names the tool (warnings aside)
  if (($(grep -c "^$name: " "$work/err") != 1)); then
    echo "FAIL $name bad-input: not exactly one message line: $(cat "$work/err")"
    failures=$((failures + 1))
  fi
fi
((failures == 0)) && echo "all exit codes as documented" || exit 1
