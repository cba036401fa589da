#!/usr/bin/env bash
# Renders every shipped scene (and the built-in one) with two builds of the CLI and checks that the
# images are bit-identical: for changes that must not change a pixel (moving code, refactoring).
# usage: tools/compare-builds.sh BASE_TESSERA NEW_TESSERA [SCENE...]   (default: scenes/*.gltf)
set -euo pipefail
base=$1 new=$2
shift 2
cd "$(dirname "$0")/.."
scenes=("$@")
[ ${#scenes[@]} -gt 0 ] || scenes=("" scenes/*.gltf)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
variants=("" "--reference" "--generic" "--no-cull" "--pow libm --rsqrt exact" "--pow poly2 --rsqrt fast" "--threads 1")
differ=0 count=0
for scene in "${scenes[@]}"; do
  input=()
  [ -n "$scene" ] && input=("$scene")
  for variant in "${variants[@]}"; do
    for size in "640 360" "333 201"; do
      set -- $size
      # shellcheck disable=SC2086  # variant holds several words on purpose
      "$base" render "${input[@]}" -o "$work/base.png" --width "$1" --height "$2" $variant >/dev/null
      # shellcheck disable=SC2086
      "$new" render "${input[@]}" -o "$work/new.png" --width "$1" --height "$2" $variant >/dev/null
      count=$((count + 1))
      if ! cmp -s "$work/base.png" "$work/new.png"; then
        echo "DIFFERS: ${scene:-built-in} $variant at $1x$2"
        differ=$((differ + 1))
      fi
    done
  done
  echo "${scene:-built-in}: compared"
done
echo "$((count - differ)) identical, $differ differ"
[ "$differ" -eq 0 ]
