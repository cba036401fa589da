#!/bin/sh
# The README's embedding snippet (the cpp block after "examples/render_scene.cpp") is made of lines of
# examples/render_scene.cpp, so that the program the package test builds is the one the README shows.
#   readme_example.sh README.md examples/render_scene.cpp
set -eu
readme=$1 example=$2
snippet=$(awk '/examples\/render_scene.cpp/ {found = 1} found && /^```cpp/ {inside = 1; next} inside && /^```/ {exit} inside' "$readme")
[ -n "$snippet" ] || { echo "readme_example: no cpp block after examples/render_scene.cpp in $readme" >&2; exit 1; }
printf '%s\n' "$snippet" | sed 's/^[[:space:]]*//; s/[[:space:]]*$//' | grep -v '^$' | while IFS= read -r line; do
    if ! sed 's/^[[:space:]]*//; s/[[:space:]]*$//' "$example" | grep -qxF -- "$line"; then
        echo "readme_example: $readme shows a line that $example lacks: $line" >&2
        exit 1
    fi
done
