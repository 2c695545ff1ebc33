#!/usr/bin/env bash
# One entry point for a fresh Debian 12 machine:
#   scripts/bootstrap.sh demo   install what is missing, build, run the main job
#   scripts/bootstrap.sh test   install what is missing, build, run the tests
#   scripts/bootstrap.sh build  install what is missing, build
#   scripts/bootstrap.sh pipeline [preset]
#                               install, build, run the whole pipeline
#                               (scripts/pipeline.sh: dataset to Table 1)
# Safe to run any number of times: packages already installed are skipped and
# the build is incremental.
set -euo pipefail

cd "$(dirname "$0")/.."

# Every Debian package the build needs. libopenblas0-openmp matters: without
# it LibTorch falls back to the reference BLAS (a GRU step measured 10x
# slower).
PACKAGES=(
  g++ cmake ninja-build pkg-config
  zlib1g-dev  # gzip sidecars of per-episode data (src/nmc/core/gzip.h)
  libembree-dev nlohmann-json3-dev libcli11-dev libstb-dev
  libtorch-dev libopenblas0-openmp
  libgloo-dev  # Gloo's headers, which c10d's ProcessGroupGloo.hpp includes (nmc launch, groups)
  libgtest-dev libbenchmark-dev
  pybind11-dev python3-dev python3-numpy python3-pytest
)

# The tests also need a real browser for the study report's check
# (ctest report.chromium).
TEST_PACKAGES=(chromium)

install_packages() {
  local missing=()
  for p in "${PACKAGES[@]}" "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" ||
      missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    echo "bootstrap: all $(( ${#PACKAGES[@]} + $# )) packages present"
    return
  fi
  echo "bootstrap: installing ${missing[*]}"
  local sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

build() {
  # The Python module (python/, pybind11) is configured too; its tests are
  # in the ctest suite. `build nmc` builds only the CLI (the demo does not
  # wait for the test binaries); no argument builds everything.
  cmake --preset release -DNMC_BUILD_PYTHON=ON >/dev/null
  cmake --build --preset release ${1:+--target "$1"}
}

mode="${1:-demo}"
case "$mode" in
  demo)
    install_packages
    build nmc
    ./build/release/apps/nmc/nmc demo --out out/demo
    ;;
  test)
    install_packages "${TEST_PACKAGES[@]}"
    build
    ctest --preset release
    ;;
  build)
    install_packages
    build
    ;;
  pipeline)
    install_packages
    build
    scripts/pipeline.sh "${2:-small}"
    ;;
  *)
    echo "usage: scripts/bootstrap.sh demo|test|build|pipeline [preset]" >&2
    exit 2
    ;;
esac
