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
  # libraries (docs/dependencies.md says what each is for)
  libeigen3-dev liborocos-kdl-dev liburdfdom-dev libfcl-dev libccd-dev
  nlohmann-json3-dev libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev
  libtbb-dev libyaml-cpp-dev libassimp-dev
  # assimp's CMake config links libz.so, which libassimp-dev does not pull in
  zlib1g-dev
  # drawing graphs
  graphviz
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps.sh: all ${#packages[@]} packages already installed"
  exit 0
fi

echo "install-deps.sh: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
