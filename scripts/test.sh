#!/usr/bin/env bash
# The one test command: installs what is missing, builds, runs every test (unit, corpus, integration).
# Then the short fuzz run (scripts/fuzz.sh ci: a fixed number of inputs per libFuzzer target, about a minute
# each); FUZZ=0 skips it, FUZZ_SECONDS=N runs each target for N seconds instead.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j "$(nproc)" --timeout 600
if [ "${FUZZ:-1}" != 0 ]; then bash scripts/fuzz.sh "${FUZZ_SECONDS:-ci}"; fi
