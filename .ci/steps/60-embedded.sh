#!/usr/bin/env bash
# Embedded target (docs/embedded.md): cross-compile the core for the Cortex-M7 (arm-none-eabi,
# QEMU mps2-an500) and for aarch64 Linux (qemu-user); run the test firmware in emulation and
# compare it with the host build on the shared vectors; run the core's doctest suite under
# qemu-aarch64; print the budgets (image size, working memory, instructions per frame) and the
# per-stage instruction profile of measure() from callgrind on a scalar host build.
set -euo pipefail
cd "$(dirname "$0")/../.."
export DEBIAN_FRONTEND=noninteractive

pkgs=(gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib qemu-system-arm qemu-user
      g++-aarch64-linux-gnu valgrind)
missing=()
for p in "${pkgs[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
if ((${#missing[@]})); then
  echo "-- installing ${missing[*]}"
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

echo "-- Cortex-M7: cmake --workflow --preset cortex-m7"
cmake --workflow --preset cortex-m7

echo "-- aarch64: cmake --workflow --preset aarch64"
cmake --workflow --preset aarch64

echo "-- budgets"
python3 firmware/tools/budgets.py --build build/cortex-m7 --json build/cortex-m7/budgets.json

echo "-- where the instructions go (callgrind, host build with the scalar kernels the M7 runs)"
cmake -S . -B build/embedded-scalar -G Ninja -DCMAKE_BUILD_TYPE=Release -DCVS_WITH_OPENCV=OFF \
  -DCVS_BUILD_TESTS=OFF -DCVS_BUILD_FIRMWARE_SIM=OFF -DCVS_BUILD_EMBEDDED=OFF \
  "-DCMAKE_CXX_FLAGS=-DCVS_NO_SIMD -g" >/dev/null
cmake --build build/embedded-scalar -j 2 --target cvs_frame_bench >/dev/null
python3 firmware/tools/stage_profile.py --bench build/embedded-scalar/core/cvs_frame_bench \
  --frame build/cortex-m7/firmware/vectors/320x240/cylinder.bgr --width 320 --height 240 --distance 0.6
