#!/usr/bin/env bash
# Fails when a tracked file refers to something outside the checkout: the development reference
# folder beside it (shared/, one level up), the variable that used to point there, an absolute path into a
# developer's machine, or a CMake path that climbs out of the source tree. A user's clone has
# nothing beside it, so a build, test, benchmark, fuzz seed or tool that reads such a path works
# for its author and fails for everyone else. Run by scripts/test.sh and by ctest (SelfContained).
#
#   scripts/check-self-contained.sh [SOURCE_DIR]
set -euo pipefail
cd "${1:-$(dirname "$0")/..}"

# Every tracked file, plus untracked files that are not ignored (what the next commit may add).
mapfile -d '' files < <(git ls-files -z --cached --others --exclude-standard)

self=scripts/check-self-contained.sh
patterns=(
  '\.\./shared'                          # the reference folder beside the development checkout
  'SLITHERS_SHARED_DIR'                  # the variable that pointed there
  '/work/(main|shared)'                  # a development machine's absolute paths
  '(PROJECT|CMAKE)_SOURCE_DIR\}/\.\.'    # CMake paths that climb out of the source tree
)
status=0
for pattern in "${patterns[@]}"; do
  hits=()
  for f in "${files[@]}"; do
    [ "$f" = "$self" ] && continue
    [ -f "$f" ] || continue
    if grep -IqE -- "$pattern" "$f"; then hits+=("$f"); fi
  done
  if [ ${#hits[@]} -gt 0 ]; then
    status=1
    for f in "${hits[@]}"; do
      grep -InE -- "$pattern" "$f" | sed "s|^|$f:|" >&2
    done
  fi
done
if [ $status -ne 0 ]; then
  echo "check-self-contained: the lines above refer to paths outside the checkout; copy what they" \
       "need into the repository (tests/data, docs/reference) and refer to it there" >&2
  exit 1
fi
echo "check-self-contained: ${#files[@]} files, no path outside the checkout"
