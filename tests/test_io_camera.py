"""The OpenCV camera backend on a real video file written with cv2.VideoWriter."""
from __future__ import annotations

import numpy as np
import pytest

cv2 = pytest.importorskip("cv2")

from cvs_embedded.io.base import SourceError  # noqa: E402
from cvs_embedded.io.camera import CvCamera, check_camera, parse_camera_source  # noqa: E402


@pytest.fixture
def video(tmp_path):
    path = tmp_path / "clip.avi"
    w = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 15.0, (160, 120))
    assert w.isOpened()
    for i in range(12):
        img = np.zeros((120, 160, 3), np.uint8)
        img[:, : 10 * (i + 1)] = (0, 0, 255)  # a red bar growing by 10 px per frame
        w.write(img)
    w.release()
    return path


def test_reads_every_frame_of_a_file_then_ends(video):
    t = iter(np.arange(100) * 0.1)
    with CvCamera(str(video), clock=lambda: float(next(t))) as cam:
        frames = []
        while (f := cam.read()) is not None:
            frames.append(f)
        assert cam.actual[:2] == (160, 120)
    assert len(frames) == 12
    for i, f in enumerate(frames):
        assert f.image.shape == (120, 160, 3) and f.image.dtype == np.uint8
        red = f.image[60, :, 2] > 128
        assert abs(int(red.sum()) - 10 * (i + 1)) <= 2
    assert [f.t_s for f in frames[:3]] == pytest.approx([0.0, 0.1, 0.2])


def test_source_parsing_and_errors(tmp_path):
    assert parse_camera_source("0") == 0
    assert parse_camera_source("rtsp://cam/1") == "rtsp://cam/1"
    with pytest.raises(ValueError, match="empty"):
        parse_camera_source(" ")
    with pytest.raises(ValueError, match="width"):
        CvCamera(0, width=-5)
    with pytest.raises(SourceError, match="not found"):
        CvCamera(str(tmp_path / "missing.avi")).open()
    garbage = tmp_path / "garbage.avi"
    garbage.write_bytes(b"not a video")
    with pytest.raises(SourceError, match="cannot open"):
        CvCamera(str(garbage)).open()
    with pytest.raises(SourceError, match="before open"):
        CvCamera(0).read()
    name, ok, detail = check_camera(str(tmp_path / "missing.avi"))
    assert not ok and "not found" in detail


def test_check_camera_reports_the_frame_size(video):
    name, ok, detail = check_camera(str(video))
    assert ok and "160x120" in detail
