"""Camera through ``cv2.VideoCapture``: a device index (``0``), a video file or a stream URL."""
from __future__ import annotations

import time
from typing import Callable, Optional, Union

import numpy as np

from .base import Frame, FrameSource, SourceError

__all__ = ["CvCamera", "parse_camera_source", "check_camera"]


def parse_camera_source(text: Union[str, int]) -> Union[str, int]:
    """``"0"`` -> device 0; anything else (a path or ``rtsp://...``/``http://...``) stays a string."""
    if isinstance(text, int):
        if text < 0:
            raise ValueError(f"camera index must be >= 0, got {text}")
        return text
    s = str(text).strip()
    if not s:
        raise ValueError("camera source is empty; give a device index, a video file or a URL")
    return int(s) if s.isdigit() else s


class CvCamera(FrameSource):
    """Frames from OpenCV. ``width``/``height``/``fps`` are requested from the device (a file keeps
    its own); the frames actually delivered are checked to be (H, W, 3) uint8."""

    def __init__(self, source: Union[str, int] = 0, *, width: Optional[int] = None, height: Optional[int] = None,
                 fps: Optional[float] = None, clock: Callable[[], float] = time.monotonic):
        self.source = parse_camera_source(source)
        for name, v in (("width", width), ("height", height)):
            if v is not None and (not isinstance(v, int) or v <= 0):
                raise ValueError(f"{name} must be a positive integer, got {v!r}")
        if fps is not None and not fps > 0:
            raise ValueError(f"fps must be positive, got {fps!r}")
        self.width, self.height, self.fps = width, height, fps
        self._clock = clock
        self._cap = None
        self._is_file = isinstance(self.source, str) and "://" not in self.source

    def open(self) -> "CvCamera":
        import cv2

        if self._cap is not None:
            return self
        if self._is_file:
            from pathlib import Path

            if not Path(self.source).exists():
                raise SourceError(f"camera: video file not found: {self.source}")
        cap = cv2.VideoCapture(self.source)
        if not cap.isOpened():
            cap.release()
            what = f"device {self.source}" if isinstance(self.source, int) else repr(self.source)
            raise SourceError(f"camera: cannot open {what}; check that it is connected and not in use "
                              "(device index, video file or stream URL)")
        if self.width:
            cap.set(cv2.CAP_PROP_FRAME_WIDTH, self.width)
        if self.height:
            cap.set(cv2.CAP_PROP_FRAME_HEIGHT, self.height)
        if self.fps:
            cap.set(cv2.CAP_PROP_FPS, self.fps)
        self._cap = cap
        return self

    @property
    def actual(self) -> tuple[int, int, float]:
        """(width, height, fps) the device reports."""
        import cv2

        if self._cap is None:
            raise SourceError("camera is not open")
        return (int(self._cap.get(cv2.CAP_PROP_FRAME_WIDTH)), int(self._cap.get(cv2.CAP_PROP_FRAME_HEIGHT)),
                float(self._cap.get(cv2.CAP_PROP_FPS)))

    def read(self) -> Optional[Frame]:
        if self._cap is None:
            raise SourceError("CvCamera.read() before open()")
        ok, img = self._cap.read()
        t = self._clock()
        if not ok or img is None:
            if self._is_file:
                return None  # end of the file
            raise SourceError(f"camera {self.source!r}: no frame (disconnected?)")
        if img.ndim == 2:
            import cv2

            img = cv2.cvtColor(img, cv2.COLOR_GRAY2BGR)
        if img.dtype != np.uint8 or img.ndim != 3 or img.shape[2] != 3:
            raise SourceError(f"camera {self.source!r}: unexpected frame {img.shape} {img.dtype}; "
                              "expected (H, W, 3) uint8 BGR")
        return Frame(t_s=t, image=img)

    def close(self) -> None:
        if self._cap is not None:
            self._cap.release()
            self._cap = None


def check_camera(source: Union[str, int], width: Optional[int] = None, height: Optional[int] = None,
                 fps: Optional[float] = None) -> tuple[str, bool, str]:
    name = f"camera {source}"
    try:
        with CvCamera(source, width=width, height=height, fps=fps) as cam:
            f = cam.read()
            if f is None:
                return name, False, "opened but delivered no frame"
            w, h, r = cam.actual
            return name, True, f"{f.image.shape[1]}x{f.image.shape[0]} frames (device reports {w}x{h} @ {r:g} fps)"
    except (SourceError, ValueError) as exc:
        return name, False, str(exc)
