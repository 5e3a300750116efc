#!/usr/bin/env bash
# Install, build and run the whole test suite through CTest.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
vtv_install_deps
vtv_build -DVTOLVERIFY_TESTS=ON -DVTOLVERIFY_MPI=ON
ctest --test-dir "$VTV_BUILD" --output-on-failure -j "$(nproc)"
