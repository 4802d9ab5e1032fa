#!/usr/bin/env bash
# One-stop set-up for a fresh Debian 12 machine (run as root, or with sudo available).
#   bash tools/setup.sh run    # install, build, run `agedem scenarios/testD.toml`
#   bash tools/setup.sh test   # install, build, run the test suite (ctest -L unit)
# Environment: AGEDEM_BUILD_DIR (default build), AGEDEM_WERROR (default OFF; CI sets ON).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
mode="${1:-test}"
build="${AGEDEM_BUILD_DIR:-build}"

packages=(build-essential cmake ninja-build pkg-config libeigen3-dev libsundials-dev
  libfftw3-dev libboost-dev libspdlog-dev libfmt-dev libgtest-dev libgmock-dev
  libtomlplusplus-dev libcli11-dev nlohmann-json3-dev libsuitesparse-dev libopenblas-dev gnuplot-nox
  libnlopt-dev libnlopt-cxx-dev libopenmpi-dev openmpi-bin)

install_deps() {
  local missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]})); then
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    echo "installing: ${missing[*]}"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
}

build_all() {
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DAGEDEM_WERROR="${AGEDEM_WERROR:-OFF}"
  cmake --build "$build" -j "$(nproc)"
}

install_deps
build_all
case "$mode" in
  run)  "$build/agedem" scenarios/testD.toml ;;
  test) ctest --test-dir "$build" -L unit --output-on-failure -j "$(nproc)" ;;
  build) ;;
  *) echo "usage: tools/setup.sh run|test|build" >&2; exit 2 ;;
esac
