#!/usr/bin/env bash
# Shared control: the EMG onset tests against NeuroKit2's generator and the nidaqmx backend tests
# need their packages (optional for users: `pip install cvs-embedded[daq]`); then the closed-loop demo
# for a few trials and the trigger-to-preshape latency benchmark (rolling vs paper mode).
set -euo pipefail
cd "$(dirname "$0")/../.."
python3 -m pip install -q nidaqmx neurokit2

echo "-- tests that need them (skipped by the main run without): EMG onsets vs NeuroKit2, the nidaqmx backend"
python3 -m pytest -q -p no:cacheprovider -rs tests/test_emg_onsets.py tests/test_io_daq.py

echo "-- demo: 1 subject x 18 objects, rolling mode"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
python3 -m cvs_embedded demo --subjects 1 --quiet --out "$out"

echo "-- EMG onset detection on NeuroKit2's generator (delay, misses, false triggers per minute)"
python3 benchmarks/bench_onset.py --minutes 0.5

echo "-- trigger-to-preshape latency benchmark"
python3 benchmarks/bench_trigger.py --n 40
