#!/usr/bin/env bash
# Installs the Debian bookworm packages Unfold builds and tests with; does nothing when all are present.
# Usage: install-deps.sh [fuzz]
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libcpp-httplib-dev libssl-dev zlib1g-dev libbrotli-dev
  nlohmann-json3-dev libdraco-dev libtinygltf-dev libstb-dev
  libeigen3-dev libsuitesparse-dev libopenmesh-dev libgtest-dev
  # --redis: the hiredis client library, and redis-server for the replica tests (never enabled as a service).
  libhiredis-dev redis-server
  # An optimised BLAS for CHOLMOD's supernodal kernels (the reference BLAS is ~1.5x slower on big charts), in
  # its threaded build: that one may be called from several threads at once (core/param/sparse_solver.cpp).
  libopenblas0-pthread
)
# `install-deps.sh fuzz` adds what scripts/fuzz.sh needs: clang-16 with libFuzzer and the ASan/UBSan runtimes
# (Debian's clang-14 cannot compile our <expected>), and libomp-14-dev only for an omp.h clang accepts (the code
# still links GCC's libgomp).
if [ "${1:-}" = fuzz ]; then packages+=(clang-16 libclang-rt-16-dev libomp-14-dev); fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && { echo "install-deps: all packages present"; exit 0; }

echo "install-deps: installing ${missing[*]}"
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
