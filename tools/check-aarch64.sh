#!/bin/sh
# Cross-builds tessera::core and its tests for aarch64 (Debian's g++-aarch64-linux-gnu; the core and the
# tests of it need GLM and Catch2 alone, both header-only) and runs them under qemu-aarch64:
#   1. every core test case but the [slow] ones, on the NEON kernels (the default there);
#   2. the kernel tests on the baseline kernels (TESSERA_ISA=baseline: the portable C++ of simd.h);
#   3. the package test's core-only consumer, built against the installed core: its flat and per-ISA
#      normal shaders must draw their triangle exactly (tests/consumer/main.cpp).
#   tools/check-aarch64.sh [WORK_DIR]        (default: build-aarch64)
set -eu
src=$(cd "$(dirname "$0")/.." && pwd)
work=${1:-$src/build-aarch64}
mkdir -p "$work"
work=$(cd "$work" && pwd)  # absolute: CMAKE_PREFIX_PATH is read from the consumer's build folder
qemu="qemu-aarch64 -L /usr/aarch64-linux-gnu"
cross="-G Ninja -DCMAKE_SYSTEM_NAME=Linux -DCMAKE_SYSTEM_PROCESSOR=aarch64 -DCMAKE_CXX_COMPILER=aarch64-linux-gnu-g++"
# shellcheck disable=SC2086  # $cross and $qemu are lists of arguments
cmake -S "$src" -B "$work/tessera" $cross -DTESSERA_GLTF=OFF -DTESSERA_IMAGE=OFF \
  "-DCMAKE_CROSSCOMPILING_EMULATOR=$(echo $qemu | tr ' ' ';')" >/dev/null
cmake --build "$work/tessera"

tests="$work/tessera/tests/tessera_tests"
echo "aarch64: core tests on NEON (qemu-aarch64)"
# shellcheck disable=SC2086
$qemu "$tests" '~[slow]'
echo "aarch64: kernel tests on the baseline (qemu-aarch64)"
# shellcheck disable=SC2086
TESSERA_ISA=baseline $qemu "$tests" \
  '[isa]~[slow],[simd]~[slow],[phong]~[slow],[raster]~[slow],[render]~[slow],[stability]~[slow]'

rm -rf "$work/prefix"
cmake --install "$work/tessera" --prefix "$work/prefix" >/dev/null
# shellcheck disable=SC2086
cmake -S "$src/tests/consumer" -B "$work/consumer" $cross -DCMAKE_BUILD_TYPE=Release -DCONSUMER_CORE_ONLY=ON \
  -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF >/dev/null
cmake --build "$work/consumer"
echo "aarch64: core-only consumer (qemu-aarch64)"
# shellcheck disable=SC2086
$qemu "$work/consumer/tessera_consumer"
