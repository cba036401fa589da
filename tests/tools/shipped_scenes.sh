#!/usr/bin/env bash
# The scene files committed in scenes/ (the built-in default scene among them, embedded from
# scenes/demo_spot.gltf) are exactly what the generator writes from tools/scenes/scene_builders.cpp.
# usage: shipped_scenes.sh TESSERA_MAKE_SCENES SCENES_DIR WORK_DIR
set -euo pipefail
generator=$1 shipped=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
"$generator" "$work" >/dev/null
status=0
for file in "$work"/*; do
  name=$(basename "$file")
  if ! cmp -s "$file" "$shipped/$name"; then
    echo "scenes/$name differs from what tessera-make-scenes writes (run it with scenes/ as OUTDIR)"; status=1
  fi
done
for file in "$shipped"/*.gltf "$shipped"/*.glb; do
  [ -e "$file" ] || continue
  [ -e "$work/$(basename "$file")" ] || { echo "scenes/$(basename "$file") is not written by the generator"; status=1; }
done
[ "$status" -eq 0 ] && echo "every shipped scene is what the generator writes"
exit "$status"
