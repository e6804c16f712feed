import json
import subprocess
import sys

import cv2
import pytest

from cvs_embedded.cli import main


def test_classify_example_prints_the_grasp(capsys):
    assert main(["classify", "--example"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("grasp LL")
    s_cm = float(out.split("S = ")[1].split()[0])
    l_cm = float(out.split("L = ")[1].split()[0])
    assert s_cm == pytest.approx(4.0, rel=0.03) and l_cm == pytest.approx(16.0, rel=0.03)


def test_classify_json_and_annotate(tmp_path, capsys):
    from cvs_embedded.cli.classify import example_path

    out_png = tmp_path / "fig5.png"
    assert main(["classify", str(example_path()), "--distance", "0.30", "--json", "--annotate", str(out_png)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["grasp"] == "LL" and doc["found"] is True
    assert doc["short_m"] == pytest.approx(0.04, rel=0.03)
    img = cv2.imread(str(out_png))
    src = cv2.imread(str(example_path()))
    assert img is not None and img.shape == src.shape
    assert (img != src).any(axis=2).sum() > 500  # outline, axes and text were drawn


def test_classify_with_camera_intrinsics(capsys):
    from cvs_embedded.cli.classify import example_path

    # twice the focal length: the object comes out half as large
    assert main(["classify", str(example_path()), "--distance", "0.30", "--camera", "1108.6,1108.6,319.5,239.5",
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["long_m"] == pytest.approx(0.08, rel=0.03)


@pytest.mark.parametrize("args,msg", [
    (["classify", "missing.png", "--distance", "0.3"], "no such file"),
    (["classify", "{bad}", "--distance", "0.3"], "not an image"),
    (["classify", "--example", "--distance", "-1"], "distance_m must be positive"),
    (["classify", "--example", "--distance", "nan"], "NaN"),
    (["classify", "{ok}"], "--distance is required"),
])
def test_classify_errors_are_one_line_and_exit_2(tmp_path, args, msg):
    bad = tmp_path / "bad.png"
    bad.write_bytes(b"not an image")
    from cvs_embedded.cli.classify import example_path

    args = [a.replace("{bad}", str(bad)).replace("{ok}", str(example_path())) for a in args]
    proc = subprocess.run([sys.executable, "-m", "cvs_embedded", *args], capture_output=True, text=True)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and msg in lines[0], proc.stderr


def test_bad_camera_argument_is_a_usage_error():
    proc = subprocess.run([sys.executable, "-m", "cvs_embedded", "classify", "--example", "--camera", "1,2"],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "fx,fy,cx,cy" in proc.stderr
