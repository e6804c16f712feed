#!/usr/bin/env bash
# Set up on a fresh machine and run the main job: the paper's reach-pick-place experiment closed
# loop in simulation (virtual subjects, 3-D scenes, SRF04 model, the firmware simulator over a
# pty), then classify the example image shipped with the package (annotated like Fig. 5).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh
mkdir -p out
${PYTHON:-python3} -m cvs_embedded demo --out out/demo "$@"
${PYTHON:-python3} -m cvs_embedded classify --example --annotate out/example_annotated.png
