#!/usr/bin/env bash
# Install, build and run the whole test suite through CTest, twice:
#   1. the Release build (g++), as users run it, with the library installed into a
#      temporary prefix and examples/pd_attitude built and run against it alone (CTest's
#      installed_example);
#   2. the suite under AddressSanitizer + UndefinedBehaviorSanitizer with warnings as errors
#      (Debian's clang-16, which also builds the libFuzzer targets), all but the tests
#      labelled end_to_end and the test cases of that label (tests/CMakeLists.txt: they run
#      in step 1), then each fuzz target
#      at once for VTV_FUZZ_SECONDS (default 30) on a copy of its seed corpus.
# VTV_QUICK=1 stops after step 1 (for a quick check while developing; CI runs all).
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
if [ "${VTV_QUICK:-0}" = 1 ]; then vtv_install_deps; else vtv_install_deps "${VTV_SAN_PACKAGES[@]}"; fi
# The benchmarks are not built here (no test runs them): configure with the defaults, or
# -DVTOLVERIFY_BENCH=ON, to build them (docs/benchmark.md).
vtv_build -DVTOLVERIFY_TESTS=ON -DVTOLVERIFY_MPI=ON -DVTOLVERIFY_BENCH=OFF
# CTest's installed_example installs the Release build into a scratch prefix and builds and
# runs examples/pd_attitude against the installed package alone.
ctest --test-dir "$VTV_BUILD" --output-on-failure -j "$(nproc)"
[ "${VTV_QUICK:-0}" = 1 ] && exit 0

echo "vtolverify: the suite again under ASan + UBSan, -Werror, but the end-to-end tests ($VTV_SAN_BUILD)"
vtv_build_sanitized
vtv_sanitizer_env
ctest --test-dir "$VTV_SAN_BUILD" --output-on-failure -j "$(nproc)" -LE end_to_end
vtv_fuzz "${VTV_FUZZ_SECONDS:-30}"
