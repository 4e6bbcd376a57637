#!/usr/bin/env bash
# Per-stage timings and triangles per second (segmentation, unfolding, whole job) for every mesh of the corpus
# (or the files given). Not part of the tests. THREADS=1,2 runs each mesh once per thread count (default: the
# hardware concurrency); the output does not depend on it, only the unfold time should.
# With no files it also generates the 2M-triangle noisy sphere (node $CORPUS/generate.mjs) into
# build/generated/ the first time, and times it last. The corpus is $UNFOLD_CORPUS_DIR, else ../shared/corpus.
set -euo pipefail
cd "$(dirname "$0")/.."
[ -f build/build.ninja ] || cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build --target unfold-bench -j 2 >/dev/null
threads=()
[ -n "${THREADS:-}" ] && threads=(--threads "$THREADS")
if [ $# -eq 0 ]; then
  corpus="${UNFOLD_CORPUS_DIR:-../shared/corpus}"
  large=build/generated/large/large_noisy_sphere_2m.glb
  if [ ! -f "$large" ] && command -v node >/dev/null && [ -f "$corpus/generate.mjs" ]; then
    node "$corpus/generate.mjs" --out=build/generated --only=large_noisy_sphere_2m >/dev/null
  fi
  mapfile -t files < <(find "$corpus/assets" "$corpus/draco" "$corpus/scans" "$corpus/synthetic" -type f \
    \( -name '*.glb' -o -name '*.gltf' -o -name '*.drc' \) | sort)
  [ -f "$large" ] && files+=("$large")
  set -- "${files[@]}"
fi
exec build/tests/unfold-bench "${threads[@]}" "$@"
