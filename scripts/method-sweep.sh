#!/usr/bin/env bash
# Every parameterization method on disc-topology meshes, whole (segmentation none), judged by uvjudge: one
# line per mesh and method (charts, flips, overlapping pairs, L2 stretch, qc mean, mean |ln area ratio|,
# seconds), then per method the median qc against lscm's and the median area distortion. Needs node.
#   scripts/method-sweep.sh [GLB...]   default: scripts/disc-meshes.mjs's meshes + the corpus's open scan
#   env: OUT=dir (default build/sweep), METHODS="lscm abf ..." (default: all)
set -euo pipefail
cd "$(dirname "$0")/.."
judge=../shared/tools/uvjudge/uvjudge.mjs
out=${OUT:-build/sweep}
methods=${METHODS:-"lscm scp abf bff cetm circle_patterns arap slim tutte floater harmonic"}
mkdir -p "$out/meshes"
if [ $# -eq 0 ]; then
  node scripts/disc-meshes.mjs "$out/meshes" >/dev/null
  set -- "$out"/meshes/*.glb
  [ -f ../shared/corpus/scans/spot_head_open.glb ] && set -- "$@" ../shared/corpus/scans/spot_head_open.glb
fi
results="$out/results.tsv"
: >"$results"
for file in "$@"; do
  name=$(basename "${file%.*}")
  for method in $methods; do
    glb="$out/$name.$method.glb" metrics="$out/$name.$method.json"
    start=$(date +%s.%N)
    if ! build/client/unfold local "$file" -o "$glb" --metrics "$metrics" --quiet --segmentation none \
        --method "$method" 2>"$out/$name.$method.err"; then
      printf '%s\t%s\tFAILED\n' "$name" "$method" | tee -a "$results"; continue
    fi
    seconds=$(echo "$(date +%s.%N) - $start" | bc)
    uv=$(node -e "console.log(require(require('path').resolve('$metrics')).primitives[0].uv_set)")
    node "$judge" "$glb" --uv "$uv" --json - 2>/dev/null | node -e "
      let s='';process.stdin.on('data',d=>s+=d).on('end',()=>{const t=JSON.parse(s).total;
      const o=t.overlaps&&t.overlaps.pairs!==undefined?t.overlaps.pairs:(t.overlaps&&t.overlaps.count);
      console.log(['$name','$method',t.charts,t.flips.count,o,t.stretch.L2.toFixed(4),t.angle.qcMean.toFixed(4),
                   t.area.meanAbsLogRatio.toFixed(4),Number('$seconds').toFixed(2)].join('\t'))})" | tee -a "$results"
  done
done
echo "median over meshes (qc / lscm's qc, area |ln ratio| / lscm's):"
node -e "
const rows=require('fs').readFileSync('$results','utf8').trim().split('\n').map(l=>l.split('\t')).filter(r=>r[2]!=='FAILED');
const by={};for(const r of rows){(by[r[1]]??={})[r[0]]=r;}
const med=a=>{a=a.slice().sort((x,y)=>x-y);return a.length?a[Math.floor((a.length-1)/2)]:NaN};
for(const m of Object.keys(by)){const q=[],a=[];let flips=0;for(const [mesh,r] of Object.entries(by[m])){
  flips+=Number(r[3]);const l=by.lscm&&by.lscm[mesh];if(l){q.push(r[6]/l[6]);a.push(r[7]/l[7]);}}
  console.log(m.padEnd(16),'qc/lscm',med(q).toFixed(4),'area/lscm',med(a).toFixed(3),'flips',flips);}"
