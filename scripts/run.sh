#!/usr/bin/env bash
# The main job: installs what is missing, builds Release, starts unfold-server on 127.0.0.1:8080.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
mkdir -p data
cat <<'TXT'

unfold-server is starting on http://127.0.0.1:8080 (Ctrl-C stops it). Try it from another shell:

  curl -s -X POST --data-binary @../shared/corpus/assets/Duck.glb \
       -H 'Content-Type: model/gltf-binary' 'http://127.0.0.1:8080/v1/jobs?resolution=1024&padding=2'
  curl -s http://127.0.0.1:8080/v1/jobs/<id>                       # state, stage, progress
  curl -s -o duck_uv.glb http://127.0.0.1:8080/v1/jobs/<id>/result  # the UV-augmented GLB
  curl -s http://127.0.0.1:8080/v1/jobs/<id>/metrics                # distortion and packing metrics

or with the client:  build/client/unfold submit ../shared/corpus/assets/Duck.glb -o duck_uv.glb --metrics duck.json

TXT
exec build/server/unfold-server --host 127.0.0.1 --port 8080 --data-dir data "$@"
