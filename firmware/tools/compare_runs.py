"""Run the test firmware on two platforms and compare what they print.

    python compare_runs.py --reference build/host/cvs_fw_selftest_320x240 \
        --target qemu-system-arm -M mps2-an500 ... -kernel cvs_fw_selftest_320x240 [--log-dir DIR]

Both runs must print the pass string. Their result lines (frame, decision, emg, sm, actions) must
agree: the same keys, identical discrete values (found, reason, grasp, area, states, events,
actions, times), and floats within the tolerance below. Floats are compared through the IEEE-754
bits each line carries (``1.234567:0x3f9e0610``). Lines starting with "budget" and the header's
platform name are platform facts and are not compared.

Tolerance: |a - b| <= ABS_TOL + REL_TOL * max(|a|, |b|) with REL_TOL = 1e-5, ABS_TOL = 1e-6 (metres,
pixels, radians, volts). With -ffp-contract=off every build rounds the same operations the same
way; what may differ is the last bit of a libm function (atan2, sqrt of double) between glibc and
newlib. The report says how many floats were bit-identical.
"""
from __future__ import annotations

import argparse
import math
import struct
import subprocess
import sys
from pathlib import Path

REL_TOL = 1e-5
ABS_TOL = 1e-6
PASS = "CVS-EMBEDDED-SELFTEST: PASS"
COMPARED = ("frame", "decision", "emg", "sm", "actions", "selftest")
IGNORED_KEYS = {"platform"}


def run(cmd: list[str], log: Path | None, timeout: float) -> tuple[list[str], str | None]:
    """The program's lines, and why it did not pass (None when it did)."""
    try:
        proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=timeout)
    except subprocess.TimeoutExpired:
        raise SystemExit(f"FAIL: {' '.join(cmd)} did not finish within {timeout:.0f} s")
    except FileNotFoundError as exc:
        raise SystemExit(f"FAIL: cannot run {cmd[0]}: {exc}")
    text = proc.stdout.decode("utf-8", "replace")
    if log is not None:
        log.parent.mkdir(parents=True, exist_ok=True)
        log.write_text(text)
    failure = None
    if proc.returncode != 0 or PASS not in text:
        tail = "\n".join(text.splitlines()[-8:])
        failure = f"{' '.join(cmd)} exited with {proc.returncode} without the pass string:\n{tail}"
    return text.splitlines(), failure


def parse(line: str) -> tuple[str, dict[str, str]]:
    head, _, rest = line.partition(" ")
    fields: dict[str, str] = {}
    for tok in rest.split():
        k, sep, v = tok.partition("=")
        if sep:
            fields[k] = v
    return head, fields


def as_float(v: str) -> float | None:
    """The exact float of 'decimal:0xBITS', else None."""
    dec, sep, bits = v.partition(":")
    if not sep or not bits.startswith("0x"):
        return None
    return struct.unpack("<f", struct.pack("<I", int(bits, 16)))[0]


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if "--target" not in argv:
        print("usage: compare_runs.py [--log-dir DIR] [--name N] --reference EXE... --target CMD...", file=sys.stderr)
        return 2
    i = argv.index("--target")
    target_cmd = argv[i + 1:]
    ap = argparse.ArgumentParser()
    ap.add_argument("--reference", required=True, nargs="+")
    ap.add_argument("--log-dir", type=Path)
    ap.add_argument("--name", default="run")
    ap.add_argument("--timeout", type=float, default=600.0)
    args = ap.parse_args(argv[:i])
    logs = args.log_dir
    ref, ref_fail = run(args.reference, logs / f"reference_{args.name}.txt" if logs else None, args.timeout)
    tgt, tgt_fail = run(target_cmd, logs / f"target_{args.name}.txt" if logs else None, args.timeout)

    def results(lines: list[str]) -> list[tuple[str, dict[str, str]]]:
        return [parse(ln) for ln in lines if ln.split(" ", 1)[0] in COMPARED]

    a, b = results(ref), results(tgt)
    problems: list[str] = [f"the {who} did not pass: {why}" for who, why in
                           (("reference", ref_fail), ("target", tgt_fail)) if why]
    if len(a) != len(b):
        problems.append(f"{len(a)} result lines on the reference, {len(b)} on the target")
    n_float = n_exact = 0
    worst = 0.0
    for idx, ((ha, fa), (hb, fb)) in enumerate(zip(a, b)):
        where = f"line {idx + 1} ({ha} {fa.get('id', '')})"
        if ha != hb or set(fa) != set(fb):
            problems.append(f"{where}: different lines: {ha} {sorted(fa)} vs {hb} {sorted(fb)}")
            continue
        for k in fa:
            if k in IGNORED_KEYS:
                continue
            va, vb = fa[k], fb[k]
            xa, xb = as_float(va), as_float(vb)
            if xa is None or xb is None:
                if va != vb:
                    problems.append(f"{where}: {k} = {va} on the reference, {vb} on the target")
                continue
            n_float += 1
            if va == vb:
                n_exact += 1
                continue
            if math.isnan(xa) or math.isnan(xb):
                problems.append(f"{where}: {k} = {va} vs {vb}")
                continue
            diff = abs(xa - xb)
            scale = max(abs(xa), abs(xb))
            worst = max(worst, diff / (ABS_TOL + REL_TOL * scale))
            if diff > ABS_TOL + REL_TOL * scale:
                problems.append(f"{where}: {k} = {va} vs {vb} (difference {diff:.3g} beyond tolerance)")
    for p in problems[:40]:
        print("MISMATCH", p)
    grasps = [f["grasp"] for h, f in a if h == "decision"]
    print(f"compared {len(a)} result lines: {n_float} floats, {n_exact} bit-identical, "
          f"worst difference {worst:.3f} of the tolerance (rel {REL_TOL:g}, abs {ABS_TOL:g}); "
          f"grasps {' '.join(grasps)}; state-machine lines {sum(1 for h, _ in a if h == 'sm')}")
    if problems:
        print(f"FAIL: {len(problems)} differences")
        return 1
    print("PASS: the target reproduces the reference")
    return 0


if __name__ == "__main__":
    sys.exit(main())
