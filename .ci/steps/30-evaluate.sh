#!/usr/bin/env bash
# The paper's accuracy study in silico, reduced to fit CI: Table 2's 18 objects x 2 distances x
# one trial x ten frames under all four conditions (plain, textured, clutter, dim), two worker
# processes (about 4 minutes on 2 cores).
# Prints the table (accuracies next to the paper's 84/90/93 %, confusion matrix, size errors)
# and keeps results.json and the PNG plots in build/evaluate. Override with CVS_EVAL_TRIALS and
# CVS_EVAL_CONDITIONS (e.g. CVS_EVAL_TRIALS=5 CVS_EVAL_CONDITIONS=all for the full study).
set -euo pipefail
cd "$(dirname "$0")/../.."
TRIALS="${CVS_EVAL_TRIALS:-1}"
CONDITIONS="${CVS_EVAL_CONDITIONS:-all}"
python3 -m cvs_embedded.cli evaluate --trials "$TRIALS" --conditions "$CONDITIONS" --distances 0.3,0.5 \
  --jobs 2 --seed 0 --out build/evaluate --no-progress
for f in results.json confusion.png fig8.png size_errors.png; do
  test -s "build/evaluate/$f" || { echo "evaluate did not write $f"; exit 1; }
done
