#!/usr/bin/env bash
# Set up on a fresh machine and run the main job: classify the example image shipped with the package.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh
mkdir -p out
${PYTHON:-python3} -m cvs_embedded classify --example --annotate out/example_annotated.png
