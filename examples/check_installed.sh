#!/usr/bin/env bash
# The library as an outside project sees it: installs a built tree into a scratch prefix,
# then configures, builds and runs examples/pd_attitude against that prefix only (a copy
# of the example's sources, no package registry, no path into the build or source tree).
#   examples/check_installed.sh BUILD_DIR WORK_DIR [CXX_COMPILER]
# Exit status: non-zero when the install, the build or the example's checks fail.
set -euo pipefail
build="$1" cxx="${3:-}"
mkdir -p "$2" && work="$(cd "$2" && pwd)"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
rm -rf "$work" && mkdir -p "$work"
prefix="$work/prefix"
cmake --install "$build" --prefix "$prefix" >"$work/install.log"
# The layers' internal headers are not part of the package.
if find "$prefix/include" -name '*.hpp' | grep -v "^$prefix/include/vtolverify/" | grep -q .; then
  echo "check_installed: headers outside include/vtolverify/ were installed" >&2; exit 1
fi
cp -r "$here/pd_attitude" "$work/src"
compiler=()
[ -n "$cxx" ] && compiler=(-DCMAKE_CXX_COMPILER="$cxx")
cmake -S "$work/src" -B "$work/build" -DCMAKE_BUILD_TYPE=Release "${compiler[@]}" \
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF >"$work/configure.log"
found="$(sed -n 's/^vtolverify_DIR:PATH=//p' "$work/build/CMakeCache.txt")"
case "$found" in
  "$prefix"/*) ;;
  *) echo "check_installed: vtolverify was found at '$found', not in $prefix" >&2; exit 1 ;;
esac
cmake --build "$work/build" -j "$(nproc)" >"$work/build.log"
"$work/build/pd_attitude"
