"""The embedded build's tools and shared vectors (firmware/, tests/data/embedded, docs/embedded.md).

The firmware itself runs under ctest (host, and QEMU in the cortex-m7 / aarch64 presets); these
tests cover what feeds it and judges it: the TOML -> C++ defaults generator, the vector embedder,
the run comparison, and the vectors against the Python API (the third consumer of the same files).
"""
from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
TOOLS = ROOT / "firmware" / "tools"
VECTORS = ROOT / "tests" / "data" / "embedded"
DEFAULTS = ROOT / "python" / "cvs_embedded" / "data" / "defaults.toml"
INC = ROOT / "core" / "include" / "cvs"
STRUCTS = [f"vision:VisionConfig:{INC / 'vision_config.hpp'}", f"hand:HandGeometry:{INC / 'rules.hpp'}",
           f"rules:RuleFractions:{INC / 'rules.hpp'}"]


def tool(name: str, *args: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, str(TOOLS / name), *map(str, args)], capture_output=True, text=True)


# ---- gen_defaults.py --------------------------------------------------------------------------

def gen_defaults(toml: Path, out: Path, structs: list[str] = STRUCTS) -> subprocess.CompletedProcess[str]:
    extra = [a for s in structs for a in ("--struct", s)]
    return tool("gen_defaults.py", "--toml", toml, "--python-path", ROOT / "python", "--out", out, *extra)


def test_defaults_header_holds_every_key_exactly(tmp_path: Path) -> None:
    from cvs_embedded.config import config_from_dict, _read_toml

    out = tmp_path / "defaults_generated.hpp"
    r = gen_defaults(DEFAULTS, out)
    assert r.returncode == 0, r.stderr
    text = out.read_text()
    cfg = config_from_dict(_read_toml(DEFAULTS))
    for key, value in vars(cfg.vision).items():
        if isinstance(value, float):
            assert f"inline constexpr double {key} = {value.hex()}" in text, key
        else:
            assert f" {key} = " in text, key
    # derived by the package, not re-derived in C++
    assert f"dc_alpha = {cfg.emg.dc_alpha.hex()}" in text
    assert f"min_on_samples = {cfg.emg.min_on_samples};" in text
    assert f"release_delay_us = {round(cfg.control.release_delay_s * 1e6)};" in text
    # every member of the core's structs is filled
    assert "c.extent_profile_fraction = static_cast<float>(vision::extent_profile_fraction);" in text


@pytest.mark.skipif(shutil.which("g++") is None, reason="needs g++")
def test_defaults_header_compiles_and_fills_the_core_structs(tmp_path: Path) -> None:
    out = tmp_path / "cvs" / "defaults_generated.hpp"
    assert gen_defaults(DEFAULTS, out).returncode == 0
    src = tmp_path / "check.cpp"
    src.write_text('#include "cvs/defaults_generated.hpp"\n'
                   "static_assert(cvs::defaults::vision::close_radius_px >= 0);\n"
                   "int main() { return cvs::defaults::make_vision().validate() == cvs::Status::Ok ? 0 : 1; }\n")
    r = subprocess.run(["g++", "-std=c++17", "-fsyntax-only", f"-I{tmp_path}", f"-I{ROOT / 'core' / 'include'}",
                        str(src)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_defaults_generator_rejects_what_the_package_rejects(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(DEFAULTS.read_text().replace("close_radius_px = 1", "close_radius_px = 99"))
    r = gen_defaults(bad, tmp_path / "out.hpp")
    assert r.returncode != 0
    assert "vision.close_radius_px" in r.stderr
    assert not (tmp_path / "out.hpp").exists()


def test_defaults_generator_fails_on_a_struct_member_without_a_key(tmp_path: Path) -> None:
    header = tmp_path / "vision_config.hpp"
    header.write_text((INC / "vision_config.hpp").read_text().replace(
        "struct VisionConfig {", "struct VisionConfig {\n  float brand_new_knob = 1.0f;", 1))
    r = gen_defaults(DEFAULTS, tmp_path / "out.hpp", [f"vision:VisionConfig:{header}"])
    assert r.returncode != 0
    assert "brand_new_knob" in r.stderr


# ---- gen_vectors.py ---------------------------------------------------------------------------

def test_vectors_are_embedded_in_bgr_order_with_their_readings(tmp_path: Path) -> None:
    r = tool("gen_vectors.py", "--manifest", VECTORS / "manifest.json", "--profile", "160x120", "--out-dir", tmp_path)
    assert r.returncode == 0, r.stderr
    man = json.loads((VECTORS / "manifest.json").read_text())
    frame = man["profiles"][0]["frames"][0]
    ppm = (VECTORS / frame["file"]).read_bytes()
    rgb = np.frombuffer(ppm[-160 * 120 * 3:], np.uint8).reshape(120, 160, 3)
    bgr = np.frombuffer((tmp_path / f"{frame['id']}.bgr").read_bytes(), np.uint8).reshape(120, 160, 3)
    assert np.array_equal(bgr, rgb[:, :, ::-1])
    header = (tmp_path / "cvs_fw" / "vectors.hpp").read_text()
    assert f'"{frame["expected_grasp"]}"' in header and "kReadings = 10" in header
    emg = np.fromfile(tmp_path / "emg.f32", dtype="<f4").reshape(-1, 2)
    csv = np.loadtxt(VECTORS / "emg_trace.csv", delimiter=",", skiprows=1, dtype=np.float32)
    assert np.array_equal(emg, csv)


def test_vector_embedder_names_the_bad_file(tmp_path: Path) -> None:
    data = tmp_path / "data"
    shutil.copytree(VECTORS, data, ignore=shutil.ignore_patterns("*.py"))
    (data / "160x120" / "rubber.ppm").write_bytes(b"P3\n160 120\n255\n0 0 0\n")
    r = tool("gen_vectors.py", "--manifest", data / "manifest.json", "--profile", "160x120", "--out-dir", tmp_path / "o")
    assert r.returncode != 0 and "rubber.ppm" in r.stderr and "P6" in r.stderr
    r = tool("gen_vectors.py", "--manifest", data / "manifest.json", "--profile", "99x99", "--out-dir", tmp_path / "o")
    assert r.returncode != 0 and "no profile '99x99'" in r.stderr


# ---- compare_runs.py --------------------------------------------------------------------------

def fake_firmware(tmp_path: Path, name: str, lines: list[str]) -> list[str]:
    script = tmp_path / f"{name}.py"
    script.write_text("print(" + repr("\n".join(lines)) + ")\n")
    return [sys.executable, str(script)]


REF = ["selftest profile=8x8 platform=a",
       "frame id=x reading=0 found=1 reason=none S=0.050000:0x3d4ccccd area=10",
       "budget frame id=x instructions=100",
       "sm id=x t_us=5 from=IDLE to=ESTIMATING",
       "CVS-EMBEDDED-SELFTEST: PASS failures=0"]


def compare(tmp_path: Path, target: list[str]) -> subprocess.CompletedProcess[str]:
    return tool("compare_runs.py", "--reference", *fake_firmware(tmp_path, "ref", REF),
                "--target", *fake_firmware(tmp_path, "tgt", target))


def test_compare_passes_on_identical_results_whatever_the_platform_and_budget(tmp_path: Path) -> None:
    tgt = [REF[0].replace("platform=a", "platform=b"), REF[1], "budget frame id=x instructions=999", *REF[3:]]
    r = compare(tmp_path, tgt)
    assert r.returncode == 0, r.stdout
    assert "1 floats, 1 bit-identical" in r.stdout


def test_compare_accepts_a_float_within_tolerance(tmp_path: Path) -> None:
    # 0x3d4cccce is the next float after 0.05 (one ulp, ~4e-9)
    r = compare(tmp_path, [REF[0], REF[1].replace("0x3d4ccccd", "0x3d4cccce"), *REF[2:]])
    assert r.returncode == 0, r.stdout
    assert "0 bit-identical" in r.stdout


@pytest.mark.parametrize("change", [
    ("0.050000:0x3d4ccccd", "0.051000:0x3d50e560"),   # S off by 1 mm
    ("area=10", "area=11"),                           # a discrete value
    ("to=ESTIMATING", "to=IDLE"),                     # the state-machine trace
])
def test_compare_fails_on_a_difference(tmp_path: Path, change: tuple[str, str]) -> None:
    tgt = [ln.replace(*change) for ln in REF]
    r = compare(tmp_path, tgt)
    assert r.returncode == 1
    assert "MISMATCH" in r.stdout


def test_compare_fails_when_a_run_does_not_pass(tmp_path: Path) -> None:
    r = compare(tmp_path, REF[:-1] + ["CVS-EMBEDDED-SELFTEST: FAIL failures=1"])
    assert r.returncode == 1 and "target did not pass" in r.stdout


# ---- the shared vectors through the Python API -------------------------------------------------

def read_ppm_bgr(path: Path) -> np.ndarray:
    data = path.read_bytes()
    magic, size, maxval, pixels = data.split(b"\n", 3)
    w, h = map(int, size.split())
    assert magic == b"P6" and maxval == b"255"
    return np.frombuffer(pixels, np.uint8).reshape(h, w, 3)[:, :, ::-1]


def test_vectors_give_the_papers_grasp_through_the_python_api() -> None:
    pytest.importorskip("cvs_embedded._core")
    import cvs_embedded as cvs

    man = json.loads((VECTORS / "manifest.json").read_text())
    for prof in man["profiles"]:
        c = prof["camera"]
        vision = cvs.Vision(cvs.Camera(prof["width"], prof["height"], c["fx"], c["fy"], c["cx"], c["cy"]))
        for f in prof["frames"]:
            img = read_ppm_bgr(VECTORS / f["file"])
            valid = [d for d in f["distance_readings_m"] if d > 0]  # 0 is the sonar drop-out
            d = vision.estimate([img] * len(valid), valid)
            assert str(d.grasp) == f["expected_grasp"], (prof["name"], f["id"], d)
            assert d.n_valid == len(valid)
