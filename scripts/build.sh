#!/usr/bin/env bash
# Configures and builds Release into build/ (both executables: build/server/unfold-server, build/client/unfold).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build build -j "$(nproc)"
