#!/usr/bin/env bash
# The main job on the embedded defaults: install, build, write the verification report.
# Usage: scripts/run-main.sh [OUT_DIR]   (default: out/report)
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
vtv_install_deps
vtv_build -DVTOLVERIFY_TESTS=OFF
out="${1:-$VTV_ROOT/out/report}"
"$VTV_BUILD/vtolverify" report --out "$out"
