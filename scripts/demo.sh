#!/usr/bin/env bash
# Quick start, command 1: installs the dependencies, builds everything, runs the demo.
#   scripts/demo.sh [-o OUTDIR]     (extra arguments go to `cfverify demo`)
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "$(id -u)" -eq 0 ]; then
  scripts/install-deps.sh
else
  echo "demo.sh: not root: skipping scripts/install-deps.sh (run it as root once)" >&2
fi
build_dir=$(scripts/build.sh | tail -n 1)
"$build_dir/cfverify" demo "$@"
