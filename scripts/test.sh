#!/usr/bin/env bash
# The one test command: installs what is missing, builds, runs every test (unit, corpus, integration).
# FUZZ_SECONDS=N also runs each libFuzzer target for N seconds first (scripts/fuzz.sh); it is off by default
# until the short run is made reproducible (see README, "Fuzzing and sanitizers").
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
fuzz_seconds="${FUZZ_SECONDS:-0}"
if [ "$fuzz_seconds" -gt 0 ]; then bash scripts/fuzz.sh "$fuzz_seconds"; fi
ctest --test-dir build --output-on-failure -j "$(nproc)" --timeout 600
