#!/bin/sh
# Installs what a fresh Debian 12 machine lacks to build and test Tessera (run as root). qemu-user
# runs the kernels on emulated CPUs of each instruction-set level (tests/CMakeLists.txt).
set -e
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends \
  ca-certificates g++ cmake ninja-build pkg-config \
  libglm-dev libtinygltf-dev nlohmann-json3-dev libopenimageio-dev openimageio-tools \
  catch2 libbenchmark-dev qemu-user >/dev/null
# Node.js and the Khronos glTF-Validator, pinned in tools/gltf-validator/package-lock.json, for the
# loader's oracle test (tests/tools/gltf_oracle.sh). The machine's own node and npm where node >= 18 is
# there (such a nodejs conflicts with Debian's npm package), else Debian's nodejs and npm.
node_major=$(node -p 'process.versions.node.split(".")[0]' 2>/dev/null || echo 0)
if [ "$node_major" -lt 18 ]; then
  apt-get install -y -qq --no-install-recommends nodejs npm >/dev/null
elif ! command -v npm >/dev/null 2>&1; then
  apt-get install -y -qq --no-install-recommends npm >/dev/null
fi
(
  cd "$(dirname "$0")/gltf-validator"
  node -e 'const want = require("./package.json").dependencies["gltf-validator"];
           process.exit(require("./node_modules/gltf-validator/package.json").version === want ? 0 : 1)' 2>/dev/null ||
    npm ci --no-audit --no-fund --loglevel=error >/dev/null
)
