"""Background readers: the control loop gets the newest frame / reading without blocking, and a
device error reaches it as a SourceError."""
from __future__ import annotations

import time

import numpy as np
import pytest

cv2 = pytest.importorskip("cv2")

from cvs_embedded.controller import EventLog  # noqa: E402
from cvs_embedded.io.background import LatestFrame, LatestPing  # noqa: E402
from cvs_embedded.io.base import DistanceSource, Ping, SourceError  # noqa: E402
from cvs_embedded.io.camera import CvCamera  # noqa: E402


class _Ranger(DistanceSource):
    """A ranger whose first ping waits until released and that fails once told to (stands in for a
    DAQ counter pair)."""

    def __init__(self):
        import threading

        self.n = 0
        self.gate = threading.Event()
        self.fail = threading.Event()

    def read(self) -> Ping:
        self.gate.wait()
        time.sleep(0.001)
        self.n += 1
        if self.fail.is_set():
            raise OSError("counter timed out")
        return Ping(t_s=float(self.n), distance_m=0.1 * self.n)


def _wait(cond, timeout=5.0):
    t0 = time.monotonic()
    while not cond():
        if time.monotonic() - t0 > timeout:
            raise AssertionError("timed out")
        time.sleep(0.002)


def test_latest_frame_returns_each_new_frame_once(tmp_path):
    path = tmp_path / "v.avi"
    w = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 10.0, (32, 24))
    for i in range(5):
        w.write(np.full((24, 32, 3), 40 * i, np.uint8))
    w.release()
    with LatestFrame(CvCamera(str(path))) as cam:
        _wait(lambda: cam.count == 5)
        f = cam.read()
        assert f is not None and f.image.shape == (24, 32, 3)
        assert int(f.image.mean()) == pytest.approx(160, abs=8)  # the newest: the last frame
        assert cam.read() is None                                 # nothing new since


def test_latest_ping_never_blocks_and_reports_errors():
    r = _Ranger()
    with LatestPing(r) as us:
        first = us.read()              # the ranger is still blocked in its first ping
        assert first.distance_m is None
        r.gate.set()
        _wait(lambda: us.count >= 5)
        p = us.read()
        assert p.distance_m == pytest.approx(0.1 * p.t_s)
        r.fail.set()
        _wait(lambda: us._error is not None)
        with pytest.raises(SourceError, match="counter timed out"):
            us.read()


def test_event_log_bounds_memory():
    log = EventLog(max_events=100)
    seen = []
    log.sinks.append(seen.append)
    for i in range(250):
        log.add(i * 0.01, "tick", i=i)
    assert len(log.events) <= 100 and log.events[-1]["i"] == 249
    assert len(seen) == 250  # sinks see everything
