#!/usr/bin/env bash
# Checks that a change keeps every result byte-identical: builds the command line of a base
# revision (in a temporary git worktree) and of the working tree, runs both on the bundled and
# test scenarios (demo, generate, verify in both modes, relax, graph drawing, mesh, contacts, fk
# and ik), and compares every file they write and every JSON document they print.
#   scripts/compare-results.sh [REV]     (default HEAD: the last commit against the work tree)
# Exit code 0 when everything is identical; 1 with the differences listed otherwise.
# Environment: JOBS (default nproc); COMPARE_DIR (default build-compare) holds both builds and
# outputs.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
rev=${1:-HEAD}
base_commit=$(git rev-parse --verify "$rev^{commit}")
work=${COMPARE_DIR:-$root/build-compare}
mkdir -p "$work"

launcher=()
if command -v ccache >/dev/null 2>&1; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR=$root CCACHE_NOHASHDIR=true
fi
generator=()
if command -v ninja >/dev/null 2>&1; then generator=(-G Ninja); fi

# build SOURCE_DIR BUILD_DIR: only the command line, Release, as users build it.
build() {
  local src=$1 dir=$2
  if [ ! -f "$dir/CMakeCache.txt" ]; then
    cmake -S "$src" -B "$dir" "${generator[@]}" "${launcher[@]}" -DCMAKE_BUILD_TYPE=Release \
      -DCFVERIFY_BUILD_TESTS=OFF -DCFVERIFY_BUILD_BENCHMARKS=OFF >&2
  fi
  cmake --build "$dir" -j "${JOBS:-$(nproc)}" --target cfverify >&2
}

# The base revision's tree, with the viewer's packages of the work tree when its lock matches.
base_src=$work/base-src
if [ -d "$base_src" ]; then git worktree remove --force "$base_src"; fi
git worktree prune
git worktree add --detach "$base_src" "$base_commit" >/dev/null
trap 'git -C "$root" worktree remove --force "$base_src" 2>/dev/null || true' EXIT
if cmp -s "$root/viewer/package-lock.json" "$base_src/viewer/package-lock.json"; then
  ln -s "$root/viewer/node_modules" "$base_src/viewer/node_modules"
else
  (cd "$base_src/viewer" && npm ci --no-audit --no-fund >&2)
fi
rm -rf "$work/base-build"  # the worktree's path is reused: never trust an old cache there
echo "compare-results: building $rev ($base_commit) and the work tree" >&2
build "$base_src" "$work/base-build"
build "$root" "$work/head-build"

# run_all BINARY OUT: every command whose output is compared, from inside OUT so that the paths
# the documents name are the same on both sides, and on the work tree's data (both binaries
# read the same files). A failing command's exit code and stderr's error lines are part of what
# is compared.
run_all() {
  local bin=$1 out=$2 data=$root/data
  export CFVERIFY_DATA_DIR=$data
  rm -rf "$out"
  mkdir -p "$out"
  (
    cd "$out"
    run() {
      local name=$1
      shift
      local rc=0
      "$@" >"$name.stdout" 2>"$name.stderr" || rc=$?
      echo "$rc" >"$name.exit"
      # Progress and timing lines are not results; keep only the error lines of stderr.
      grep -E '"error"|error:' "$name.stderr" >"$name.errors" || true
      rm -f "$name.stderr"
    }
    local peg=$data/scenarios/peg_in_hole.yaml corner=$data/scenarios/cube_in_corner.yaml
    local full=$data/scenarios/test/full.yaml
    local parts=$data/parts/agh_peg_hole
    run demo "$bin" demo -o demo --threads 2
    rm -f demo.stdout  # its log names the data folder and the time taken
    run generate_full "$bin" generate "$full" -o full.graph.json --threads 2 --json
    sed -i -E 's/"(seconds|relaxation_seconds)": [^,}]*/"\1": 0/' generate_full.stdout
    run verify_full "$bin" verify "$full" -o verify_full --threads 2
    run verify_peg_parallel "$bin" verify "$peg" -o verify_peg_parallel --mode parallel
    run verify_corner_parallel "$bin" verify "$corner" -o verify_corner_parallel --mode parallel \
      --seed 7
    run relax_corner "$bin" relax "$corner" --from 0 --to 1 -o relax_corner.csv --json
    run graph_good "$bin" graph --in "$data/graphs/test/good.json" --a box:0.1,0.1,0.1 \
      --b box:1,1,0.1 --svg graph_good.svg --json
    run mesh_box "$bin" mesh --in "$parts/4gon_box_t5mm.stl" --scale 0.001 --json
    run contacts_peg "$bin" contacts --a "$parts/4gon_peg.stl" --scale-a 0.001 \
      --b "$parts/4gon_box_t5mm.stl" --scale-b 0.001 --pose-a "0.0003536 0 0 1 0 0 0" --json
    run fk_kuka "$bin" fk --urdf "$data/robots/kuka361/kuka361.urdf" --q "0 0.3 0.5 0 0.4 0" --json
    run ik_kr16 "$bin" ik --urdf "$data/robots/kuka_kr16_2/kr16_2.urdf" \
      --pose "0.9 0.2 1.0 0 1 0 0" --all --json
  )
}
run_all "$work/base-build/cfverify" "$work/base-out"
run_all "$work/head-build/cfverify" "$work/head-out"

if diff -r "$work/base-out" "$work/head-out" >"$work/differences.txt"; then
  echo "compare-results: identical to $rev ($(find "$work/head-out" -type f | wc -l) files)"
else
  echo "compare-results: results differ from $rev:" >&2
  head -n 80 "$work/differences.txt" >&2
  exit 1
fi
