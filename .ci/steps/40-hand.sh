#!/usr/bin/env bash
# Hand link: fuzz the firmware frame parser and dispatcher with libFuzzer (clang from Debian)
# for a bounded time, failing on any finding; then print the hand benchmark.
set -euo pipefail
cd "$(dirname "$0")/../.."
export DEBIAN_FRONTEND=noninteractive
FUZZ_SECONDS="${CVS_HAND_FUZZ_SECONDS:-60}"

if ! command -v clang++ >/dev/null || ! ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1; then
  apt-get install -y -qq --no-install-recommends clang libclang-rt-14-dev >/dev/null
fi

echo "-- building the libFuzzer target (clang, ASan + UBSan)"
cmake -S . -B build/hand-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCVS_FW_FUZZ=ON -DCVS_BUILD_TESTS=OFF -DCVS_WITH_OPENCV=OFF >/dev/null
cmake --build build/hand-fuzz -j 2 --target fuzz_frame_parser

echo "-- fuzzing the frame parser for ${FUZZ_SECONDS} s"
corpus="$(mktemp -d)"
artifacts="$(mktemp -d)"
trap 'rm -rf "$corpus"' EXIT
cp firmware_sim/fuzz/corpus/* "$corpus"/
# libFuzzer exits non-zero on a crash, a sanitizer report, a failed invariant or a timeout.
if ! ./build/hand-fuzz/firmware_sim/fuzz_frame_parser -max_total_time="$FUZZ_SECONDS" -max_len=1024 \
     -timeout=10 -print_final_stats=1 -artifact_prefix="$artifacts/" "$corpus" 2>"$artifacts/fuzz.log"; then
  tail -n 60 "$artifacts/fuzz.log"
  echo "fuzz_frame_parser found a problem; reproducer(s) in $artifacts:" && ls -l "$artifacts"
  exit 1
fi
grep -E "^(stat::number_of_executed_units|stat::peak_rss_mb|Done)" "$artifacts/fuzz.log" || tail -n 3 "$artifacts/fuzz.log"
rm -rf "$artifacts"

echo "-- hand benchmark"
cmake -S . -B build/hand-release -G Ninja -DCMAKE_BUILD_TYPE=Release -DCVS_BUILD_TESTS=OFF -DCVS_WITH_OPENCV=OFF >/dev/null
cmake --build build/hand-release -j 2 --target cvs-firmware-sim
CVS_FIRMWARE_SIM="$PWD/build/hand-release/firmware_sim/cvs-firmware-sim" python3 benchmarks/bench_hand.py --n 300
