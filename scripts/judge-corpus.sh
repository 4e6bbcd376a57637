#!/usr/bin/env bash
# Runs `unfold local` on every corpus mesh (or the files given) and judges each result with uvjudge:
# one summary line per file, plus the service's own figures for comparison. Needs node (>= 20).
#   scripts/judge-corpus.sh [FILE...]      env: OUT=dir (default build/judge), UNFOLD_ARGS="--padding 4 ..."
set -euo pipefail
cd "$(dirname "$0")/.."
corpus=../shared/corpus
judge=../shared/tools/uvjudge/uvjudge.mjs
out=${OUT:-build/judge}
mkdir -p "$out"
[ $# -gt 0 ] || set -- $(cd "$corpus" && ls assets/*.glb assets/*.gltf assets/*/*.gltf draco/*.glb scans/*.glb synthetic/*.glb | sed "s|^|$corpus/|")
for file in "$@"; do
  name=$(basename "${file%.*}")
  if ! build/client/unfold local "$file" -o "$out/$name.glb" --metrics "$out/$name.json" --quiet ${UNFOLD_ARGS:-}; then
    echo "$name: FAILED"; continue
  fi
  uv=$(node -e "const m=require(require('path').resolve('$out/$name.json'));console.log(m.primitives[0].uv_set)")
  ours=$(node -e "const s=require(require('path').resolve('$out/$name.json')).summary;console.log('ours: charts='+s.charts+' L2='+s.stretch_l2.toFixed(4)+' qc='+s.qc_mean.toFixed(4)+' pack='+s.packing_efficiency.toFixed(4)+' t='+s.timings.total.toFixed(2)+'s')")
  theirs=$(node "$judge" "$out/$name.glb" --uv "$uv" --original "$file" --quiet 2>&1 | tail -1)
  printf '%-28s uv%s %s | %s\n' "$name" "$uv" "$theirs" "$ours"
done
