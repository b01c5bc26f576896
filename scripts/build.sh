#!/usr/bin/env bash
# Configures and builds cfverify. Used by demo.sh and test.sh; callable alone.
#   scripts/build.sh [--sanitize | --tsan] [--debug]
#   (--sanitize: ASan + UBSan in build-asan; --tsan: ThreadSanitizer in build-tsan, only the
#   tests of the parallel paths: graph generation and verification, which use TBB)
# Environment: BUILD_DIR (default build, or build-asan with --sanitize), JOBS (default nproc),
# CFVERIFY_WERROR=ON to turn warnings into errors (CI sets it).
set -euo pipefail
cd "$(dirname "$0")/.."

sanitize=OFF
tsan=OFF
build_type=Release
for arg in "$@"; do
  case "$arg" in
    --sanitize) sanitize=ON ;;
    --tsan) tsan=ON ;;
    --debug) build_type=Debug ;;
    *) echo "build.sh: unknown option '$arg'" >&2; exit 2 ;;
  esac
done
if [ "$sanitize" = ON ]; then
  build_dir=${BUILD_DIR:-build-asan}
  build_type=RelWithDebInfo
elif [ "$tsan" = ON ]; then
  build_dir=${BUILD_DIR:-build-tsan}
  build_type=RelWithDebInfo
else
  build_dir=${BUILD_DIR:-build}
fi

cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE="$build_type" \
  -DCFVERIFY_SANITIZE="$sanitize" -DCFVERIFY_TSAN="$tsan" -DCFVERIFY_WERROR="${CFVERIFY_WERROR:-OFF}" >&2
targets=()
if [ "$tsan" = ON ]; then
  targets=(--target cfverify_generation_test cfverify_verify_test cfverify_checkpoint_test
           cfverify_bundled_scenarios_test)
fi
cmake --build "$build_dir" -j "${JOBS:-$(nproc)}" "${targets[@]}" >&2
echo "$build_dir"
