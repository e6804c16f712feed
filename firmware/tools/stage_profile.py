"""Instructions per stage of PortableVision::measure(), from callgrind on a host build.

    python firmware/tools/stage_profile.py --bench build/x/core/cvs_frame_bench --frame F.bgr \
        --width 320 --height 240 --distance 0.6 [--repeats 10]

Build the bench with -DCVS_NO_SIMD (the scalar kernels the Cortex-M7 build runs) for figures in
proportion to the target's. x86-64 instructions are not Thumb-2 instructions -- the M7 needs two
for each 64-bit bitmap operation, for one -- so read the shares, and take the absolute count from
the firmware under QEMU (budgets.py).
"""
from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bench", required=True, type=Path)
    ap.add_argument("--frame", required=True, type=Path)
    ap.add_argument("--width", type=int, required=True)
    ap.add_argument("--height", type=int, required=True)
    ap.add_argument("--distance", type=float, default=0.5)
    ap.add_argument("--repeats", type=int, default=10)
    args = ap.parse_args(argv)
    for tool in ("valgrind", "callgrind_annotate"):
        if shutil.which(tool) is None:
            print(f"stage_profile: {tool} not found (apt-get install valgrind)", file=sys.stderr)
            return 2
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "callgrind.out"
        subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", str(args.bench),
                        str(args.width), str(args.height), str(args.frame), str(args.distance), str(args.repeats)],
                       check=True, capture_output=True)
        ann = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", str(out)],
                             check=True, capture_output=True, text=True).stdout
    rows = []
    for line in ann.splitlines():
        m = re.match(r"^\s*([\d,]+)\s+\(\s*[\d.]+%\)\s+(\S.*?):(.+?) \[", line)
        if not m:
            continue
        ir = int(m.group(1).replace(",", ""))
        fn = m.group(3)
        if "portable_vision.cpp" in m.group(2) or "vision_common.cpp" in m.group(2):
            name = re.sub(r"\(.*", "", fn.replace("cvs::", "").replace("(anonymous namespace)::", ""))
            rows.append((name, ir / args.repeats))
    total = next((ir for name, ir in rows if name.endswith("PortableVision::measure")), None)
    if not total:
        print("stage_profile: no PortableVision::measure in the profile (built with -g?)", file=sys.stderr)
        return 1
    seen = set()
    print(f"callgrind, host scalar build, {args.width}x{args.height}, per measure() call (inclusive):")
    print("| function | instructions | share of measure() |")
    print("|---|---|---|")
    for name, ir in rows:
        if name in seen or ir < 0.005 * total:
            continue
        seen.add(name)
        print(f"| {name} | {ir / 1e6:.2f} M | {100 * ir / total:.0f} % |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
