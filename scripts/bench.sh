#!/usr/bin/env bash
# Per-stage timings and triangles per second on corpus meshes (or the files given). Not part of the tests.
# With no arguments it also generates the 2M-triangle noisy sphere (node ../shared/corpus/generate.mjs) into
# build/generated/ the first time, and times it last.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh >/dev/null
if [ $# -eq 0 ]; then
  large=build/generated/large/large_noisy_sphere_2m.glb
  if [ ! -f "$large" ] && command -v node >/dev/null && [ -f ../shared/corpus/generate.mjs ]; then
    node ../shared/corpus/generate.mjs --out=build/generated --only=large_noisy_sphere_2m >/dev/null
  fi
  corpus=../shared/corpus
  set -- $corpus/assets/Duck.glb $corpus/assets/FlightHelmet/FlightHelmet.gltf $corpus/scans/spot.glb \
         $corpus/scans/stanford_bunny.glb $corpus/scans/armadillo.glb $corpus/synthetic/genus3_triple_torus.glb \
         $corpus/synthetic/indices_u32.glb $( [ -f "$large" ] && echo "$large" )
fi
exec build/tests/unfold-bench "$@"
