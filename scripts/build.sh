#!/usr/bin/env bash
# Configures and builds Release into build/ (build/server/unfold-server, build/client/unfold and the
# build/client/unfold-submit that `unfold submit` runs).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build build -j "$(nproc)"
