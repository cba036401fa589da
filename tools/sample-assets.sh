#!/usr/bin/env bash
# Unpacks the Khronos glTF 2.0 sample models that Debian 12 ships inside the qt3d5-examples package
# (RiggedFigure, RiggedSimple; Cesium, CC-BY 4.0) into DIR, without installing the package:
#   tools/sample-assets.sh [DIR]        (default: build/sample-assets)
# then, for example:  build/tessera render build/sample-assets/RiggedFigure/RiggedFigure.gltf -o figure.png
set -euo pipefail
dir=${1:-build/sample-assets}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "downloading qt3d5-examples (a Debian package of about 250 MB) ..."
(cd "$work" && apt-get download qt3d5-examples >/dev/null)
echo "unpacking ..."
dpkg -x "$work"/qt3d5-examples_*.deb "$work/x"
mkdir -p "$dir"
cp -r "$work"/x/usr/lib/x86_64-linux-gnu/qt5/examples/qt3d/exampleresources/assets/gltf/2.0/* "$dir"/
echo "sample models in $dir:"
ls "$dir"
