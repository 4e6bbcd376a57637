#!/usr/bin/env bash
# The one test command: installs what is missing, builds, runs every test (unit, corpus, integration).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j "$(nproc)" --timeout 600
