#!/usr/bin/env bash
# Fails when a source, test, script or build file refers to a path outside the repository:
# a folder beside the clone (the shared one of our machines), a path above the source root, or
# an absolute path into a particular machine's home or work folders. A fresh clone must build and pass alone.
# Usage: repo_paths_test.sh REPO_ROOT
set -euo pipefail
root=${1:?usage: repo_paths_test.sh REPO_ROOT}
cd "$root"

# The files that build, test or run something (documentation may quote where data came from).
if [[ $(git rev-parse --show-toplevel 2> /dev/null) == "$(pwd -P)" ]]; then
  mapfile -t files < <(git ls-files --cached --others --exclude-standard)
else
  mapfile -t files < <(find . -path ./build -prune -o -path './build-*' -prune -o -path ./.git -prune \
    -o -type f -print | sed 's|^\./||')
fi
checked=()
for f in "${files[@]}"; do
  [[ -f $f ]] || continue
  [[ $f == tests/repo_paths_test.sh ]] && continue  # this file spells the patterns out
  case $f in
    *.cpp | *.h | *.c | *.sh | *.py | *.cmake | *.slurm | *.json | *CMakeLists.txt | setup.sh | .ci/*)
      checked+=("$f")
      ;;
  esac
done

# the shared folder beside the clone, SOURCE_DIR followed by /.. (above the root), absolute
# paths into machine-specific trees.
pattern='\.\./shared|SOURCE_DIR[}"]? *"?/\.\.|(^|[^A-Za-z0-9_.])/(work|home|root|scratch|mnt|Users)/'
if ((${#checked[@]} == 0)); then
  echo "repo_paths_test: no files found under $root" >&2
  exit 1
fi
if hits=$(grep -HnE "$pattern" -- "${checked[@]}"); then
  echo "repo_paths_test: these lines refer to paths outside the repository:" >&2
  echo "$hits" >&2
  exit 1
fi
echo "repo_paths_test: ${#checked[@]} files refer only to paths inside the repository"
