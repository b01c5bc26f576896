#!/usr/bin/env bash
# Installs every system dependency of cfverify from Debian 12 packages.
# Idempotent: packages already present are left as they are. Run as root.
set -euo pipefail

if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps.sh: must run as root (apt-get install)" >&2
  exit 1
fi

packages=(
  # toolchain
  build-essential cmake pkg-config git ca-certificates clang-format
  # faster builds: Ninja, and a compiler cache that later builds (and CI runs) reuse
  ninja-build ccache
  # libraries (docs/dependencies.md says what each is for)
  libeigen3-dev liborocos-kdl-dev liburdfdom-dev libfcl-dev libccd-dev
  nlohmann-json3-dev libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev
  libtbb-dev libyaml-cpp-dev libassimp-dev
  # motion planning of the approach (OMPL), and the Boost libraries its CMake package links
  libompl-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev
  # assimp's CMake config links libz.so, which libassimp-dev does not pull in
  zlib1g-dev
  # drawing graphs
  graphviz
  # fuzzing (scripts/fuzz.sh): Clang with its libFuzzer and sanitizer runtimes
  clang libclang-rt-14-dev
  # the viewer's browser test (viewer/test/browser_test.mjs): headless Chromium and its driver
  chromium chromium-driver
  # the Python module (python/): pybind11, NumPy, and pytest for its tests
  python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest
  # placement sweeps (python -m cfverify.sweep): Dask distributed, and matplotlib for the map
  python3-distributed python3-matplotlib
)
# The viewer page (viewer/) is built with Node.js and npm. A Node.js that is already installed
# (Debian's, or one that bundles npm) is kept; Debian's own npm conflicts with the latter.
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  packages+=(nodejs npm)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps.sh: all ${#packages[@]} packages already installed"
else
  echo "install-deps.sh: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The viewer's npm packages (three.js, esbuild), exactly as viewer/package-lock.json pins them.
# Skipped when node_modules already matches the lock file (the stamp is a copy of it).
viewer_dir="$(cd "$(dirname "$0")/.." && pwd)/viewer"
stamp="$viewer_dir/node_modules/.cfverify-package-lock.json"
if [ -f "$stamp" ] && cmp -s "$stamp" "$viewer_dir/package-lock.json"; then
  echo "install-deps.sh: viewer/node_modules up to date"
else
  echo "install-deps.sh: npm ci in viewer/"
  # Node.js trusts only its own bundled roots unless told otherwise: let it also trust the
  # system's (where a site's own certificate authority is installed).
  if [ -z "${NODE_EXTRA_CA_CERTS:-}" ] && [ -f /etc/ssl/certs/ca-certificates.crt ]; then
    export NODE_EXTRA_CA_CERTS=/etc/ssl/certs/ca-certificates.crt
  fi
  (cd "$viewer_dir" && npm ci --no-audit --no-fund)
  cp "$viewer_dir/package-lock.json" "$stamp"
fi
