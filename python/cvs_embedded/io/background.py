"""Background readers for hardware that blocks: the controller's EMG loop must never wait for a
camera frame (33 ms) or an ultrasound echo (up to 36 ms). Each wrapper runs its source in a thread
and ``read()`` returns the newest item without blocking."""
from __future__ import annotations

import threading
from typing import Optional

from .base import DistanceSource, Frame, FrameSource, Ping, SourceError

__all__ = ["LatestFrame", "LatestPing"]


class _Latest:
    def __init__(self, source, name: str):
        self.source = source
        self._lock = threading.Lock()
        self._item = None
        self._fresh = False
        self._error: Optional[BaseException] = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name=name, daemon=True)
        self.count = 0

    def open(self):
        self.source.open()
        self._thread.start()
        return self

    def _loop(self) -> None:
        while not self._stop.is_set():
            try:
                item = self.source.read()
            except BaseException as exc:  # handed to the reader on its next read()
                with self._lock:
                    self._error = exc
                return
            if item is None:  # end of a file
                return
            with self._lock:
                self._item, self._fresh = item, True
                self.count += 1

    def _take(self, only_fresh: bool):
        with self._lock:
            if self._error is not None:
                raise SourceError(f"{self._thread.name}: {self._error}") from self._error
            if only_fresh and not self._fresh:
                return None
            self._fresh = False
            return self._item

    def close(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=1.0)
        self.source.close()

    def __enter__(self):
        return self.open()

    def __exit__(self, *exc) -> None:
        self.close()


class LatestFrame(_Latest, FrameSource):
    """The newest camera frame not yet returned (None when no new frame arrived)."""

    def __init__(self, camera: FrameSource):
        _Latest.__init__(self, camera, "camera-reader")

    def read(self) -> Optional[Frame]:
        return self._take(only_fresh=True)


class LatestPing(_Latest, DistanceSource):
    """The newest ultrasound reading (the thread pings at the sensor's own minimum period)."""

    def __init__(self, ranger: DistanceSource):
        _Latest.__init__(self, ranger, "ultrasound-reader")
        self.min_period_s = ranger.min_period_s

    def read(self) -> Ping:
        p = self._take(only_fresh=False)
        return p if p is not None else Ping(t_s=0.0, distance_m=None)
