"""Embed the shared test vectors (tests/data/embedded) into a firmware image at build time.

    python gen_vectors.py --manifest tests/data/embedded/manifest.json --profile 320x240 --out-dir DIR

Writes, under DIR:
  cvs_fw/vectors.hpp   the table of frames (id, expected grasp, ultrasound readings), the camera,
                       the EMG trace's length and the expected actions, as constexpr data;
  vectors_data.cpp     the pixels and samples, pulled in with the assembler's .incbin (no giant
                       initialisers to compile); the frames in B, G, R order as the core takes them;
  *.bgr, emg.f32       the raw blobs it includes (float32 little-endian, flexor/extensor interleaved).
Every input is checked: a malformed PPM, a wrong frame size or a bad CSV row fails the build with
the file and the reason.
"""
from __future__ import annotations

import argparse
import csv
import hashlib
import json
import struct
import sys
from pathlib import Path


class VectorError(Exception):
    pass


def f32(v: float) -> str:
    return struct.unpack("<f", struct.pack("<f", float(v)))[0].hex() + "f"


def cstr(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def read_ppm(path: Path) -> tuple[int, int, bytes]:
    data = path.read_bytes()
    tokens: list[bytes] = []
    pos = 0
    while len(tokens) < 4:
        while pos < len(data) and data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            while pos < len(data) and data[pos:pos + 1] != b"\n":
                pos += 1
            continue
        start = pos
        while pos < len(data) and not data[pos:pos + 1].isspace():
            pos += 1
        if start == pos:
            raise VectorError(f"{path}: truncated PPM header")
        tokens.append(data[start:pos])
    pos += 1  # the single whitespace after maxval
    if tokens[0] != b"P6":
        raise VectorError(f"{path}: expected a binary PPM (P6), got {tokens[0]!r}")
    w, h, maxval = (int(t) for t in tokens[1:])
    if maxval != 255:
        raise VectorError(f"{path}: expected 8-bit samples (maxval 255), got {maxval}")
    pixels = data[pos:pos + 3 * w * h]
    if len(pixels) != 3 * w * h:
        raise VectorError(f"{path}: expected {3 * w * h} bytes of pixels, found {len(pixels)}")
    return w, h, pixels


def rgb_to_bgr(rgb: bytes) -> bytes:
    out = bytearray(rgb)
    out[0::3], out[2::3] = rgb[2::3], rgb[0::3]
    return bytes(out)


def read_emg(path: Path) -> list[tuple[float, float]]:
    rows = []
    with open(path, newline="") as fh:
        reader = csv.reader(fh)
        header = next(reader, None)
        if header != ["flexor_v", "extensor_v"]:
            raise VectorError(f"{path}: expected the header 'flexor_v,extensor_v', got {header}")
        for lineno, row in enumerate(reader, start=2):
            if len(row) != 2:
                raise VectorError(f"{path}:{lineno}: expected 2 columns, got {len(row)}")
            try:
                rows.append((float(row[0]), float(row[1])))
            except ValueError:
                raise VectorError(f"{path}:{lineno}: not a number: {row}") from None
    if not rows:
        raise VectorError(f"{path}: no samples")
    return rows


def incbin(symbol: str, path: Path) -> str:
    return (f'asm(".section .rodata.cvs_vectors,\\"a\\",%progbits\\n"\n'
            f'    ".balign 8\\n.global {symbol}\\n{symbol}:\\n"\n'
            f'    ".incbin \\"{path.as_posix()}\\"\\n.previous\\n");\n')


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--manifest", required=True, type=Path)
    ap.add_argument("--profile", required=True)
    ap.add_argument("--out-dir", required=True, type=Path)
    args = ap.parse_args(argv)
    root = args.manifest.resolve().parent
    out = args.out_dir.resolve()
    (out / "cvs_fw").mkdir(parents=True, exist_ok=True)
    try:
        man = json.loads(args.manifest.read_text())
        profiles = {p["name"]: p for p in man["profiles"]}
        if args.profile not in profiles:
            raise VectorError(f"{args.manifest}: no profile {args.profile!r}; have {sorted(profiles)}")
        prof = profiles[args.profile]
        w, h = int(prof["width"]), int(prof["height"])
        frames = prof["frames"]
        n_readings = max(len(f["distance_readings_m"]) for f in frames)
        asm_parts, table = [], []
        for f in frames:
            fw, fh, rgb = read_ppm(root / f["file"])
            if (fw, fh) != (w, h):
                raise VectorError(f"{f['file']}: {fw}x{fh}, expected the profile's {w}x{h}")
            blob = out / f"{f['id']}.bgr"
            bgr = rgb_to_bgr(rgb)
            if not blob.exists() or blob.read_bytes() != bgr:
                blob.write_bytes(bgr)
            sym = f"cvs_vec_{args.profile}_{f['id']}"
            asm_parts.append(incbin(sym, blob))
            readings = list(f["distance_readings_m"]) + [0.0] * (n_readings - len(f["distance_readings_m"]))
            table.append((sym, f, readings))
        emg = read_emg(root / man["emg"]["file"])
        emg_blob = out / "emg.f32"
        raw = b"".join(struct.pack("<ff", a, b) for a, b in emg)
        if not emg_blob.exists() or emg_blob.read_bytes() != raw:
            emg_blob.write_bytes(raw)
        asm_parts.append(incbin(f"cvs_vec_{args.profile}_emg", emg_blob))
    except (VectorError, KeyError, ValueError) as exc:
        print(f"gen_vectors: {exc}", file=sys.stderr)
        return 1

    hdr = [
        f"// Generated by firmware/tools/gen_vectors.py from tests/data/embedded/manifest.json ({args.profile}).",
        "#pragma once",
        "#include <cstdint>",
        "",
        "extern \"C\" {",
        *[f"extern const std::uint8_t {sym}[];" for sym, _, _ in table],
        f"extern const float cvs_vec_{args.profile}_emg[];",
        "}",
        "",
        "namespace cvs::fw::vectors {",
        "",
        f"inline constexpr const char* kProfile = {cstr(args.profile)};",
        f"inline constexpr int kWidth = {w};",
        f"inline constexpr int kHeight = {h};",
        f"inline constexpr float kFx = {f32(prof['camera']['fx'])}, kFy = {f32(prof['camera']['fy'])};",
        f"inline constexpr float kCx = {f32(prof['camera']['cx'])}, kCy = {f32(prof['camera']['cy'])};",
        f"inline constexpr int kReadings = {n_readings};  ///< ultrasound readings per frame (0 = drop-out)",
        "",
        "struct Frame {",
        "  const char* id;",
        "  const char* object;",
        "  const char* expected_grasp;",
        "  const std::uint8_t* bgr;  ///< packed B, G, R rows",
        "  float distance_m;",
        "  float readings_m[kReadings];",
        "};",
        "",
        "inline const Frame kFrames[] = {",
    ]
    for sym, f, readings in table:
        rd = ", ".join(f32(r) for r in readings)
        hdr.append(f"    {{{cstr(f['id'])}, {cstr(f['object'])}, {cstr(f['expected_grasp'])}, {sym}, "
                   f"{f32(f['distance_m'])}, {{{rd}}}}},")
    hdr += [
        "};",
        f"inline constexpr int kFrameCount = {len(table)};",
        "",
        "/// EMG trace: flexor, extensor interleaved [V].",
        f"inline const float* const kEmg = cvs_vec_{args.profile}_emg;",
        f"inline constexpr long kEmgSamples = {len(emg)};",
        f"inline constexpr float kEmgSampleRateHz = {f32(man['sample_rate_hz'])};",
        "/// Non-None actions the state machine must emit over the trace; {grasp} is the frame's grasp.",
        "inline constexpr const char* kExpectedActions[] = {" +
        ", ".join(cstr(a) for a in man["emg"]["expected_actions"]) + "};",
        f"inline constexpr int kExpectedActionCount = {len(man['emg']['expected_actions'])};",
        "",
        "}  // namespace cvs::fw::vectors",
    ]
    text = "\n".join(hdr) + "\n"
    p = out / "cvs_fw" / "vectors.hpp"
    if not p.exists() or p.read_text() != text:
        p.write_text(text)
    # The digest of the blobs makes this file change whenever their content does: .incbin is
    # invisible to the build system's dependency scanning, so that is what recompiles it.
    digest = hashlib.sha256()
    for sym, f, _ in table:
        digest.update((out / f"{f['id']}.bgr").read_bytes())
    digest.update(emg_blob.read_bytes())
    src = ("// Generated by firmware/tools/gen_vectors.py: the test vectors' bytes.\n"
           f"// content sha256 {digest.hexdigest()}\n" + "".join(asm_parts))
    p = out / "vectors_data.cpp"
    if not p.exists() or p.read_text() != src:
        p.write_text(src)
    return 0


if __name__ == "__main__":
    sys.exit(main())
