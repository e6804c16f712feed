"""Print the embedded budgets of a Cortex-M7 build: image size, working memory, instructions.

    python firmware/tools/budgets.py --build build/cortex-m7 [--markdown] [--json out.json]

For each frame profile it reads the firmware image's sections (arm-none-eabi-size -A) and runs it
under QEMU mps2-an500 with -icount shift=0, where the SysTick (25 MHz) counts one tick per 40
instructions, and collects what the firmware reports:
  - arena: PortableVision::required_bytes() for the profile (the static workspace);
  - stack: the high-water mark of PortableVision::measure() (stack painted before each call);
  - instructions per measure() call (median and max over the frames of the profile).
Peak working memory = arena + measure() stack + the PortableVision object. The camera's frame
buffer (W x H x 3 bytes) is listed apart: the board's camera driver owns it.
Time at 480 MHz assumes one instruction per cycle -- an estimate: the M7 dual-issues some pairs,
and flash wait states and cache misses cost extra cycles.
Targets (DESIGN.md section 9, issue 6): <= 512 KiB working memory and <= 7 M instructions per
320 x 240 frame (about 15 ms of the 33 ms frame time at 30 fps).
"""
from __future__ import annotations

import argparse
import json
import re
import shutil
import statistics
import subprocess
import sys
from pathlib import Path

QEMU = ["qemu-system-arm", "-M", "mps2-an500", "-cpu", "cortex-m7", "-display", "none", "-monitor", "none",
        "-serial", "none", "-semihosting-config", "enable=on,target=native", "-icount", "shift=0", "-kernel"]
CLOCK_HZ = 480e6
FRAME_BUDGET_MS = 1000.0 / 30.0
MEMORY_TARGET = 512 * 1024
INSTR_TARGET = 7_000_000


def sections(size_tool: str, elf: Path) -> dict[str, int]:
    out = subprocess.run([size_tool, "-A", str(elf)], check=True, capture_output=True, text=True).stdout
    sec = {}
    for line in out.splitlines():
        m = re.match(r"^(\.\S+)\s+(\d+)\s+(\d+)", line)
        if m:
            sec[m.group(1)] = int(m.group(2))
    return sec


def core_code_bytes(elf: Path, size_tool: str) -> int:
    """Code and constants of the core itself in the image: the cvs:: (not cvs::fw::) and Eigen symbols."""
    nm = size_tool.replace("size", "nm")
    out = subprocess.run([nm, "-S", "-C", "--radix=d", str(elf)], check=True, capture_output=True, text=True).stdout
    total = 0
    for line in out.splitlines():
        parts = line.split(None, 3)
        if len(parts) == 4 and parts[2] in "TtWwRr" and ("Eigen::" in parts[3] or
                                                          ("cvs::" in parts[3] and "cvs::fw::" not in parts[3])):
            total += int(parts[1])
    return total


def fields(line: str) -> dict[str, str]:
    return dict(tok.split("=", 1) for tok in line.split() if "=" in tok)


def run_image(elf: Path) -> dict:
    proc = subprocess.run(QEMU + [str(elf)], capture_output=True, text=True, timeout=600)
    text = proc.stdout + proc.stderr
    if "CVS-EMBEDDED-SELFTEST: PASS" not in text:
        print(f"warning: {elf.name} did not pass (exit {proc.returncode}); figures below are from that run",
              file=sys.stderr)
    info: dict = {"stack": []}
    for line in text.splitlines():
        if line.startswith("budget workspace"):
            info["workspace"] = {k: int(v) for k, v in fields(line).items()}
        elif line.startswith("budget frame"):
            f = fields(line)
            info["stack"].append(int(f["stack_bytes"]))
            info.setdefault("per_frame", []).append((f["id"], int(f["instructions"])))
        elif line.startswith("budget stages"):
            f = fields(line)
            info.setdefault("stages", []).append({k: int(v) for k, v in f.items() if k not in ("id", "reading")})
        elif line.startswith("budget summary"):
            info["summary"] = {k: (int(v) if v.isdigit() else v) for k, v in fields(line).items()}
        elif line.startswith("budget emg"):
            info["emg"] = fields(line)
        elif line.startswith("frame "):
            f = fields(line)
            info.setdefault("valid", []).append(f["reason"] != "invalid_distance")
    # per-frame instruction counts of real frames (a distance drop-out returns before any pixel)
    info["instructions"] = [n for (fid, n), ok in zip(info.get("per_frame", []), info.get("valid", [])) if ok]
    info["passed"] = "CVS-EMBEDDED-SELFTEST: PASS" in text
    return info


def kib(n: int) -> str:
    return f"{n / 1024:.1f} KiB"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", required=True, type=Path, help="the cortex-m7 build directory")
    ap.add_argument("--size-tool", default="arm-none-eabi-size")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    if shutil.which(QEMU[0]) is None or shutil.which(args.size_tool) is None:
        print(f"need {QEMU[0]} and {args.size_tool} on PATH", file=sys.stderr)
        return 2
    elves = sorted((args.build / "firmware").glob("cvs_fw_selftest_*[0-9]"))
    if not elves:
        print(f"no firmware images under {args.build / 'firmware'}", file=sys.stderr)
        return 2
    rows = []
    for elf in elves:
        profile = elf.name.rsplit("_", 1)[1]
        w, h = (int(x) for x in profile.split("x"))
        sec = sections(args.size_tool, elf)
        info = run_image(elf)
        ws = info["workspace"]
        instr = info["instructions"]
        med = int(statistics.median(instr)) if instr else 0
        mx = max(instr) if instr else 0
        stack = max(info["stack"]) if info["stack"] else 0
        vision_obj = ws.get("pipeline_object", 0)
        working = ws["arena_required"] + stack
        text = sum(v for k, v in sec.items() if k in (".vectors", ".text", ".ARM.exidx", ".ARM.extab",
                                                      ".preinit_array", ".init_array", ".fini_array"))
        rows.append({
            "profile": profile, "text": text, "core_text": core_code_bytes(elf, args.size_tool), "data": sec.get(".data", 0) + sec.get(".got", 0),
            "bss": sec.get(".bss", 0), "stack_reserved": sec.get(".stack", 0), "test_vectors": sec.get(".testvectors", 0),
            "arena": ws["arena_required"], "max_runs": ws["max_runs"], "frame_buffer": ws["frame_buffer"],
            "pipeline_objects": vision_obj, "measure_stack": stack, "working_memory": working,
            "instructions_median": med, "instructions_max": mx, "frames": len(instr),
            "ms_at_480MHz": mx / CLOCK_HZ * 1e3, "emg_instructions_per_sample": float(info.get("emg", {}).get(
                "instructions_per_sample", "nan")), "passed": info["passed"], "pixels": w * h,
            "stages": info.get("stages", []),
        })

    print("Embedded budgets (Cortex-M7 build, QEMU mps2-an500, -icount shift=0; SysTick = 40 instructions/tick)")
    print()
    print("| profile | .text | .data | .bss | test vectors (flash) | arena | measure() stack | working memory "
          "| frame buffer | instructions/frame median (max) | est. ms @ 480 MHz | EMG instr/sample |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['profile']} | {r['text']} B | {r['data']} B | {r['bss']} B | {kib(r['test_vectors'])} "
              f"| {kib(r['arena'])} | {r['measure_stack']} B | {kib(r['working_memory'])} | {kib(r['frame_buffer'])} "
              f"| {r['instructions_median'] / 1e6:.2f} M ({r['instructions_max'] / 1e6:.2f} M) "
              f"| {r['ms_at_480MHz']:.1f} ms of {FRAME_BUDGET_MS:.0f} | {r['emg_instructions_per_sample']:.0f} |")
    print()
    print(f".text includes the test harness; the core's own code and constants (cvs::, Eigen symbols) are "
          f"{rows[0]['core_text']} B, plus the libm/libgcc helpers they call.")
    print(".bss holds the frame buffer, the arena and the pipeline objects (EMG rings included); "
          "working memory = arena + measure() stack high-water. ms assume 1 instruction per cycle.")
    for r in rows:
        if r["pixels"] >= 320 * 240:
            mem_ok = r["working_memory"] <= MEMORY_TARGET
            ins_ok = r["instructions_max"] <= INSTR_TARGET
            print(f"targets at {r['profile']}: working memory {kib(r['working_memory'])} "
                  f"{'within' if mem_ok else 'OVER'} 512 KiB (with the frame buffer and every pipeline object: "
                  f"{kib(r['working_memory'] + r['frame_buffer'] + r['pipeline_objects'])}); "
                  f"instructions {r['instructions_max'] / 1e6:.2f} M {'within' if ins_ok else 'OVER'} 7 M")
    for r in rows:
        if not r["stages"]:
            continue
        names = list(r["stages"][0])
        med = {n: statistics.median(st[n] for st in r["stages"]) for n in names}
        total = sum(med.values())
        print()
        print(f"per stage on the Cortex-M7 at {r['profile']} (median over {len(r['stages'])} frames, the core's stage marks):")
        print("| stage | instructions | share |")
        print("|---|---|---|")
        for n in names:
            print(f"| {n} | {med[n] / 1e6:.3f} M | {100 * med[n] / total:.0f} % |")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=2) + "\n")
    return 0 if all(r["passed"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
