# Shared by run-main.sh and run-tests.sh: install the Debian packages the build needs
# (only those missing; `apt-get update` at most once), then configure and build.
set -euo pipefail

VTV_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VTV_BUILD="${VTV_BUILD:-$VTV_ROOT/build}"

VTV_PACKAGES=(
  build-essential cmake ninja-build
  libsundials-dev libeigen3-dev libboost-test-dev
  libtoml11-dev nlohmann-json3-dev libcli11-dev
  libgnuplot-iostream-dev libboost-iostreams-dev libboost-system-dev libboost-filesystem-dev
  zlib1g-dev gnuplot-nox
  libmd4c-dev libmd4c-html0-dev  # Markdown to HTML for the report
  libflint-arb-dev  # Arb ball arithmetic: the certificates' outward rounding
  libpagmo-dev  # CMA-ES for the falsifier (analysis/searches/falsifier.hpp)
  libxsimd-dev  # SIMD lanes (sim/lane_ops.hpp)
  libopenmpi-dev openmpi-bin
  python3 util-linux  # tests/faults_cli.sh: JSON and CSV checks; setsid for gnuplot, setpriv
)

# vtv_install_deps [EXTRA_PACKAGE...]: the packages above, and any given, that are missing.
vtv_install_deps() {
  local missing=()
  for p in "${VTV_PACKAGES[@]}" "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "vtolverify: installing missing Debian packages: ${missing[*]}"
  local sudo=()
  [ "$(id -u)" -eq 0 ] || sudo=(sudo)
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

# vtv_generator DIR: Ninja for a new build directory (it keeps both cores busy where Make's
# recursive scheduling leaves one idle); nothing for an existing one, whose generator CMake
# keeps.
vtv_generator() { [ -f "$1/CMakeCache.txt" ] || echo "-GNinja"; }

vtv_build() {
  cmake -S "$VTV_ROOT" -B "$VTV_BUILD" $(vtv_generator "$VTV_BUILD") -DCMAKE_BUILD_TYPE=Release "$@"
  cmake --build "$VTV_BUILD" -j "$(nproc)"
}

# ---- the sanitizer build and the fuzz targets (scripts/run-tests.sh, step 2) ----------
VTV_SAN_BUILD="${VTV_SAN_BUILD:-$VTV_ROOT/build-asan}"
# libomp: SUNDIALS' CMake config asks for OpenMP; llvm-16: llvm-symbolizer, for file:line in
# reports; lld-16: links the instrumented executables in a third of GNU ld's time.
VTV_SAN_PACKAGES=(clang-16 libclang-rt-16-dev libomp-16-dev llvm-16 lld-16)

vtv_build_sanitized() {
  vtv_install_deps "${VTV_SAN_PACKAGES[@]}"
  # Debug: assertions (Eigen's included) on; line tables only (file:line in reports, a
  # faster build than full -g); -O1 from VTOLVERIFY_SANITIZE.
  CXX=clang++-16 cmake -S "$VTV_ROOT" -B "$VTV_SAN_BUILD" $(vtv_generator "$VTV_SAN_BUILD") -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG=-gline-tables-only -DCMAKE_EXE_LINKER_FLAGS=-fuse-ld=lld \
    -DVTOLVERIFY_FUZZ=ON -DVTOLVERIFY_WERROR=ON -DVTOLVERIFY_MPI=ON -DVTOLVERIFY_BENCH=OFF
  cmake --build "$VTV_SAN_BUILD" -j "$(nproc)"
}

vtv_sanitizer_env() {
  # Any report fails the process: ASan aborts on its first error, UBSan is built with
  # -fno-sanitize-recover, LeakSanitizer runs at exit (third-party suppressions only).
  export ASAN_OPTIONS="detect_leaks=1:detect_stack_use_after_return=1:strict_string_checks=1:check_initialization_order=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  export LSAN_OPTIONS="suppressions=$VTV_ROOT/tests/sanitizers.supp:print_suppressions=0"
  export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-16/bin/llvm-symbolizer
}

# The three fuzz targets at once, each for $1 seconds of wall time (on two cores each gets
# about 2/3 of a core: 30 s so gives each the CPU time 20 s alone gave, in half the wall
# time of three runs in turn), from the repository root (the CLI seeds name files in it), on a scratch copy
# of its corpus: the repository's corpus changes only by hand. A crash fails the run and
# leaves the input in $VTV_SAN_BUILD/fuzz-crashes/: add it to tests/fuzz/corpus/<target>/
# once fixed, where CTest replays it in every build.
vtv_fuzz() {
  local seconds="$1" t failed=0
  local crashes="$VTV_SAN_BUILD/fuzz-crashes"
  rm -rf "$crashes" && mkdir -p "$crashes"
  local -A pid
  for t in scenario campaign cli; do
    local work="$VTV_SAN_BUILD/fuzz-work/$t"
    rm -rf "$work" && mkdir -p "$work"
    echo "vtolverify: fuzzing $t for $seconds s"
    # -timeout: one input may take at most 60 s (the largest campaign validates 1e6 cells).
    (cd "$VTV_ROOT" && exec "$VTV_SAN_BUILD/fuzz_$t" -max_total_time="$seconds" -timeout=60 -rss_limit_mb=4096 \
      -close_fd_mask=3 -print_final_stats=1 -artifact_prefix="$crashes/$t-" \
      "$work" "$VTV_ROOT/tests/fuzz/corpus/$t" >"$work.log" 2>&1) &
    pid[$t]=$!
  done
  for t in scenario campaign cli; do
    local work="$VTV_SAN_BUILD/fuzz-work/$t" rc=0
    wait "${pid[$t]}" || rc=$?
    echo "vtolverify: fuzz target $t:"
    grep -E '^(Done |stat::number_of_executed_units|==[0-9]+==ERROR|SUMMARY)' "$work.log" || true
    if [ $rc -ne 0 ] || ls "$crashes/$t-"* >/dev/null 2>&1; then
      echo "vtolverify: fuzz target $t failed (exit $rc); log $work.log; inputs: $(ls "$crashes/$t-"* 2>/dev/null)"
      failed=1
    fi
  done
  return $failed
}
