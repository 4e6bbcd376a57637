#!/usr/bin/env bash
# The one test command: installs what is missing, builds, runs a short libFuzzer run of each fuzz target
# (FUZZ_SECONDS per target, default 60; FUZZ_SECONDS=0 skips it), then every test (unit, corpus, integration).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
fuzz_seconds="${FUZZ_SECONDS:-60}"
if [ "$fuzz_seconds" -gt 0 ]; then bash scripts/fuzz.sh "$fuzz_seconds"; fi
ctest --test-dir build --output-on-failure -j "$(nproc)" --timeout 600
