#!/usr/bin/env bash
# Configures and builds cfverify. Used by demo.sh, test.sh and fuzz.sh; callable alone.
#   scripts/build.sh [--sanitize | --tsan | --fuzz] [--debug]
#   --sanitize  ASan + UBSan in build-asan (Clang), the whole suite, no benchmarks
#   --tsan      ThreadSanitizer in build-tsan (GCC), only the tests of the parallel paths: graph
#               generation and verification, which use TBB
#   --fuzz      the libFuzzer targets in build-fuzz (Clang, ASan + UBSan), nothing else
# Environment: BUILD_DIR (default build, build-asan, build-tsan or build-fuzz), JOBS (default
# nproc), CFVERIFY_WERROR=ON to turn warnings into errors (CI sets it), CXX to choose another
# compiler, CCACHE_DIR (default ~/.cache/ccache) for the compiler cache.
# Prints the build folder on its last line of stdout; everything else goes to stderr.
set -euo pipefail
cd "$(dirname "$0")/.."

kind=release
build_type=Release
for arg in "$@"; do
  case "$arg" in
    --sanitize) kind=asan ;;
    --tsan) kind=tsan ;;
    --fuzz) kind=fuzz ;;
    --debug) build_type=Debug ;;
    *) echo "build.sh: unknown option '$arg'" >&2; exit 2 ;;
  esac
done

options=(-DCFVERIFY_WERROR="${CFVERIFY_WERROR:-OFF}")
targets=()
compiler=${CXX:-}
case "$kind" in
  release)
    build_dir=${BUILD_DIR:-build}
    options+=(-DCFVERIFY_BUILD_BENCHMARKS=ON)
    ;;
  asan)
    # Clang compiles the Eigen-heavy files with ASan + UBSan 1.7 times faster than GCC does.
    build_dir=${BUILD_DIR:-build-asan}
    compiler=${CXX:-clang++}
    options+=(-DCFVERIFY_SANITIZE=ON -DCFVERIFY_BUILD_BENCHMARKS=OFF)
    ;;
  tsan)
    build_dir=${BUILD_DIR:-build-tsan}
    options+=(-DCFVERIFY_TSAN=ON -DCFVERIFY_BUILD_BENCHMARKS=OFF)
    targets=(--target cfverify_generation_test cfverify_verify_test cfverify_checkpoint_test)
    ;;
  fuzz)
    build_dir=${BUILD_DIR:-build-fuzz}
    compiler=${CXX:-clang++}
    # The fuzz drivers are not held to -Werror: they are built by Clang only.
    options=(-DCFVERIFY_FUZZ=ON -DCFVERIFY_BUILD_TESTS=OFF -DCFVERIFY_BUILD_BENCHMARKS=OFF)
    for f in fuzz/fuzz_*.cc; do
      t=${f#fuzz/}
      targets+=("${t%.cc}")
    done
    targets=(--target "${targets[@]}")
    ;;
esac
if [ "$kind" != release ] && [ "$build_type" = Release ]; then
  build_type=RelWithDebInfo
fi
options+=(-DCMAKE_BUILD_TYPE="$build_type")
if [ -n "$compiler" ]; then
  options+=(-DCMAKE_CXX_COMPILER="$compiler")
fi

# Ninja when it is there, unless the folder was configured with another generator.
if [ ! -f "$build_dir/CMakeCache.txt" ] && command -v ninja >/dev/null 2>&1; then
  options+=(-G Ninja)
fi

# The compiler cache, when installed. No compile command names the source folder (tests find
# their data through common/data_dir.cc, the one file that does), and paths under it are made
# relative, so a fresh clone in another folder hits the cache of an earlier one.
if command -v ccache >/dev/null 2>&1; then
  options+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR="$PWD"
  export CCACHE_NOHASHDIR=true
  export CCACHE_MAXSIZE=${CCACHE_MAXSIZE:-10G}
fi

cmake -S . -B "$build_dir" "${options[@]}" >&2
cmake --build "$build_dir" -j "${JOBS:-$(nproc)}" "${targets[@]}" >&2
echo "$build_dir"
