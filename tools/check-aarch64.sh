#!/bin/sh
# Cross-builds tessera::core for aarch64 (Debian's g++-aarch64-linux-gnu; the core needs GLM alone),
# installs it, builds the package test's core-only consumer against it and runs it under qemu-aarch64:
# its flat and per-ISA normal shaders must draw their triangle exactly (tests/consumer/main.cpp).
#   tools/check-aarch64.sh [WORK_DIR]        (default: build-aarch64)
set -eu
src=$(cd "$(dirname "$0")/.." && pwd)
work=${1:-$src/build-aarch64}
mkdir -p "$work"
work=$(cd "$work" && pwd)  # absolute: CMAKE_PREFIX_PATH is read from the consumer's build folder
cross="-G Ninja -DCMAKE_SYSTEM_NAME=Linux -DCMAKE_SYSTEM_PROCESSOR=aarch64 -DCMAKE_CXX_COMPILER=aarch64-linux-gnu-g++"
# shellcheck disable=SC2086  # $cross is a list of arguments
cmake -S "$src" -B "$work/tessera" $cross -DTESSERA_GLTF=OFF -DTESSERA_IMAGE=OFF >/dev/null
cmake --build "$work/tessera"
rm -rf "$work/prefix"
cmake --install "$work/tessera" --prefix "$work/prefix" >/dev/null
# shellcheck disable=SC2086
cmake -S "$src/tests/consumer" -B "$work/consumer" $cross -DCMAKE_BUILD_TYPE=Release -DCONSUMER_CORE_ONLY=ON \
  -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF >/dev/null
cmake --build "$work/consumer"
qemu-aarch64 -L /usr/aarch64-linux-gnu "$work/consumer/tessera_consumer"
