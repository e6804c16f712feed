#!/usr/bin/env bash
# The whole test suite: set-up, the C++ tests through ctest, then pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh
PY=${PYTHON:-python3}
JOBS=${JOBS:-2}

echo "== C++ core: configure, build, ctest"
cmake -S . -B build/ctest -G Ninja -DCMAKE_BUILD_TYPE=Release -DCVS_BUILD_TESTS=ON >/dev/null
cmake --build build/ctest -j "$JOBS"
ctest --test-dir build/ctest --output-on-failure -j "$JOBS"

echo "== C++ core without OpenCV (the embedded configuration on the host)"
cmake -S . -B build/no-opencv -G Ninja -DCMAKE_BUILD_TYPE=Release -DCVS_WITH_OPENCV=OFF -DCVS_BUILD_TESTS=ON \
  -DCVS_BUILD_FIRMWARE_SIM=OFF >/dev/null
cmake --build build/no-opencv -j "$JOBS"
ctest --test-dir build/no-opencv --output-on-failure -j "$JOBS"

echo "== Python: pytest"
"$PY" -m pytest "$@"
