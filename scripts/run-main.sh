#!/usr/bin/env bash
# The main job on the embedded defaults: install, build, run the paper's flight.
# Usage: scripts/run-main.sh [OUT_DIR]   (default: out/paper)
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
vtv_install_deps
vtv_build -DVTOLVERIFY_TESTS=OFF
out="${1:-$VTV_ROOT/out/paper}"
"$VTV_BUILD/vtolverify" simulate --out "$out"
