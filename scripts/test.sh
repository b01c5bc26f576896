#!/usr/bin/env bash
# Quick start, command 2: installs the dependencies, builds everything, checks the formatting
# and runs the whole test suite with CTest.
#   scripts/test.sh [--sanitize | --tsan]
#   (--sanitize: an ASan + UBSan build in build-asan; --tsan: ThreadSanitizer in build-tsan)
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "$(id -u)" -eq 0 ]; then
  scripts/install-deps.sh
else
  echo "test.sh: not root: skipping scripts/install-deps.sh (run it as root once)" >&2
fi
scripts/check-format.sh
build_dir=$(scripts/build.sh "$@" | tail -n 1)
if [ "${1:-}" = --sanitize ]; then
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
elif [ "${1:-}" = --tsan ]; then
  export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$PWD/scripts/tsan.supp"
fi
filter=()
if [ "${1:-}" = --tsan ]; then
  # The tests of the parallel paths (build.sh --tsan builds only these).
  filter=(-R '^(Generation|NeighbourRules|Verify|Output|Resume|Checkpoint)')
fi
ctest --test-dir "$build_dir" --output-on-failure -j "${JOBS:-$(nproc)}" "${filter[@]}"
