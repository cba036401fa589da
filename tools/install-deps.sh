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
