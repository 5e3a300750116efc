# Shared by run-main.sh and run-tests.sh: install the Debian packages the build needs
# (only those missing; `apt-get update` at most once), then configure and build.
set -euo pipefail

VTV_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VTV_BUILD="${VTV_BUILD:-$VTV_ROOT/build}"

VTV_PACKAGES=(
  build-essential cmake
  libsundials-dev libeigen3-dev libboost-test-dev
  libtoml11-dev nlohmann-json3-dev libcli11-dev
  libgnuplot-iostream-dev libboost-iostreams-dev libboost-system-dev libboost-filesystem-dev
  zlib1g-dev gnuplot-nox
  libopenmpi-dev openmpi-bin
)

vtv_install_deps() {
  local missing=()
  for p in "${VTV_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "vtolverify: installing missing Debian packages: ${missing[*]}"
  local sudo=()
  [ "$(id -u)" -eq 0 ] || sudo=(sudo)
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

vtv_build() {
  cmake -S "$VTV_ROOT" -B "$VTV_BUILD" -DCMAKE_BUILD_TYPE=Release "$@"
  cmake --build "$VTV_BUILD" -j "$(nproc)"
}
