#!/usr/bin/env bash
# Builds the libFuzzer targets (Clang, ASan + UBSan) in build-fuzz and runs each one for a short,
# reproducible session on a seed corpus made from the repository's own files: a fixed seed and
# a fixed number of runs per target (about a minute each on 2 cores), so that a CI run explores
# the same inputs as any other run of the same commit.
#   scripts/fuzz.sh [SCALE]      (SCALE multiplies the runs; default 1, as CI runs it)
# A crash, a leak, a timeout or an uncaught exception fails the run; the input is left in
# build-fuzz/artifacts/NAME/. Copy it to fuzz/regressions/NAME/ once fixed (docs/reliability.md).
set -euo pipefail
cd "$(dirname "$0")/.."
scale=${1:-1}
# Runs per target at scale 1 (their speeds differ: mesh import is slow, XML parsing fast).
declare -A runs=([mesh]=1200 [urdf]=30000 [scenario]=30000 [graph]=3000)
build_dir=${BUILD_DIR:-build-fuzz}

BUILD_DIR=$build_dir scripts/build.sh --fuzz >/dev/null
# Every fuzz/fuzz_NAME.cc is a target.
available=()
for f in fuzz/fuzz_*.cc; do
  t=${f#fuzz/fuzz_}
  available+=("${t%.cc}")
done

# Seed corpora: every input file of the repository the target reads.
corpus_root="$build_dir/corpus"
rm -rf "$corpus_root"
mkdir -p "$corpus_root"
seed_mesh() {
  # The first byte picks the format (fuzz_mesh.cc: stl obj ply off dae).
  local i=0 ext
  for ext in stl obj ply off dae; do
    for f in data/meshes/*."$ext" data/parts/*/*."$ext"; do
      [ -f "$f" ] || continue
      [ "$(stat -c %s "$f")" -le 65536 ] || continue
      { printf "\\x$(printf %02x $i)"; cat "$f"; } >"$corpus_root/mesh/$(basename "$f")"
    done
    i=$((i + 1))
  done
}
for t in "${available[@]}"; do
  mkdir -p "$corpus_root/$t" "$build_dir/artifacts/$t"
  case "$t" in
    mesh) seed_mesh ;;
    urdf) cp data/robots/*/*.urdf "$corpus_root/$t/" ;;
    scenario) cp data/scenarios/*.yaml data/scenarios/test/*.yaml "$corpus_root/$t/" ;;
    graph) cp data/scenarios/test/*.json data/graphs/test/*.json "$corpus_root/$t/" ;;
  esac
  cp fuzz/regressions/"$t"/* "$corpus_root/$t/" 2>/dev/null || true
  rm -f "$corpus_root/$t/README"*
done

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export LSAN_OPTIONS="suppressions=$PWD/fuzz/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
status=0
for t in "${available[@]}"; do
  n=$(( ${runs[$t]:-10000} * scale ))
  echo "== fuzz_$t: $n runs, $(ls "$corpus_root/$t" | wc -l) seed inputs" >&2
  if ! "$build_dir/fuzz/fuzz_$t" -seed=1 -runs="$n" -timeout=20 \
    -rss_limit_mb=4096 -max_len=65536 -print_final_stats=1 \
    -artifact_prefix="$build_dir/artifacts/$t/" "$corpus_root/$t" 2>"$build_dir/fuzz_$t.log"; then
    echo "fuzz.sh: fuzz_$t failed; its log:" >&2
    tail -n 60 "$build_dir/fuzz_$t.log" >&2
    status=1
  else
    grep -E "stat::number_of_executed_units|cov:" "$build_dir/fuzz_$t.log" | tail -n 2 >&2
  fi
done
exit $status
