"""Record and replay whole sessions (EMG, frames, distances, events) to a documented layout.

A session is a directory::

    session.json     what is in it: format name and version, EMG sample rate, channel names and the
                     time of the first sample, counts, the configuration used, free-form notes
    emg.f32          EMG, little-endian float32, interleaved (flexor, extensor) per sample: shape (n, 2);
                     sample i was taken at  emg.t0_s + i / emg.sample_rate_hz
    frames.csv       index,t_s,file            one row per camera frame
    frames/NNNNNN.png  the frames, lossless (BGR as OpenCV writes it)
    distances.csv    t_s,distance_m,echo_s     one row per ultrasound ping; empty distance = no echo
    events.jsonl     one JSON object per line: {"t_s": ..., "kind": ..., ...} (state transitions,
                     commands sent to the hand, estimates, notes)

All times are seconds on the session's clock: the controller's EMG sample clock, at which the
frame or reading was used. A lab records
on the bench with ``Recorder`` (or ``cvs-embedded run --record DIR``) and replays offline with
``ReplayEmg``/``ReplayFrames``/``ReplayDistance``, which implement the same interfaces as the live
sources.
"""
from __future__ import annotations

import csv
import json
import time
from pathlib import Path
from typing import Any, Callable, Optional

import numpy as np

from .base import DistanceSource, EmgSource, Frame, FrameSource, Ping, SourceError

__all__ = ["Recorder", "Session", "ReplayEmg", "ReplayFrames", "ReplayDistance", "FORMAT", "VERSION"]

FORMAT = "cvs-embedded-session"
VERSION = 1


def _jsonable(v: Any) -> Any:
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    if hasattr(v, "value") and hasattr(v, "name"):  # enums
        return str(v.value) if isinstance(v.value, str) else v.name
    return str(v)


class Recorder:
    """Writes a session directory incrementally (safe to stop at any point; ``close()`` writes the
    counts into session.json)."""

    def __init__(self, path: str | Path, *, sample_rate_hz: float = 2000.0, config: Optional[dict] = None,
                 notes: str = "", overwrite: bool = False):
        self.path = Path(path)
        if self.path.exists() and any(self.path.iterdir()) and not overwrite:
            raise FileExistsError(f"session directory {self.path} is not empty (use a new directory)")
        (self.path / "frames").mkdir(parents=True, exist_ok=True)
        self.sample_rate_hz = float(sample_rate_hz)
        self._meta = {"format": FORMAT, "version": VERSION,
                      "created_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                      "emg": {"file": "emg.f32", "dtype": "<f4", "channels": ["flexor", "extensor"],
                              "sample_rate_hz": self.sample_rate_hz, "t0_s": None, "n_samples": 0},
                      "frames": {"index": "frames.csv", "dir": "frames", "format": "png", "count": 0},
                      "distances": {"file": "distances.csv", "count": 0},
                      "events": {"file": "events.jsonl", "count": 0},
                      "config": config or {}, "notes": notes}
        self._emg = open(self.path / "emg.f32", "wb")
        self._frames = open(self.path / "frames.csv", "w", newline="")
        self._frames_w = csv.writer(self._frames)
        self._frames_w.writerow(["index", "t_s", "file"])
        self._dist = open(self.path / "distances.csv", "w", newline="")
        self._dist_w = csv.writer(self._dist)
        self._dist_w.writerow(["t_s", "distance_m", "echo_s"])
        self._events = open(self.path / "events.jsonl", "w")
        self._write_meta()
        self._closed = False

    def _write_meta(self) -> None:
        tmp = self.path / "session.json.tmp"
        tmp.write_text(json.dumps(self._meta, indent=2, default=_jsonable))
        tmp.replace(self.path / "session.json")

    def emg(self, t_first: float, block: np.ndarray) -> None:
        block = np.asarray(block)
        if block.ndim != 2 or block.shape[1] != 2:
            raise ValueError(f"EMG block must have shape (n, 2), got {block.shape}")
        m = self._meta["emg"]
        if m["t0_s"] is None:
            m["t0_s"] = float(t_first)
        else:
            expect = m["t0_s"] + m["n_samples"] / self.sample_rate_hz
            if abs(t_first - expect) > 0.5 / self.sample_rate_hz:
                self.event(t_first, "emg_gap", expected_t_s=expect, got_t_s=float(t_first))
        self._emg.write(np.ascontiguousarray(block, dtype="<f4").tobytes())
        m["n_samples"] += block.shape[0]

    def frame(self, t_s: float, image: np.ndarray) -> None:
        import cv2

        i = self._meta["frames"]["count"]
        name = f"frames/{i:06d}.png"
        if not cv2.imwrite(str(self.path / name), image):
            raise OSError(f"could not write {self.path / name}")
        self._frames_w.writerow([i, repr(float(t_s)), name])
        self._meta["frames"]["count"] = i + 1

    def distance(self, t_s: float, distance_m: Optional[float], echo_s: Optional[float] = None) -> None:
        self._dist_w.writerow([repr(float(t_s)), "" if distance_m is None else repr(float(distance_m)),
                               "" if echo_s is None else repr(float(echo_s))])
        self._meta["distances"]["count"] += 1

    def event(self, t_s: float, kind: str, **data: Any) -> None:
        self._events.write(json.dumps({"t_s": float(t_s), "kind": kind, **data}, default=_jsonable) + "\n")
        self._meta["events"]["count"] += 1

    def flush(self) -> None:
        for f in (self._emg, self._frames, self._dist, self._events):
            f.flush()
        self._write_meta()

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        for f in (self._emg, self._frames, self._dist, self._events):
            f.close()
        self._write_meta()

    def __enter__(self) -> "Recorder":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class Session:
    """A recorded session opened for reading."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        meta_path = self.path / "session.json"
        if not meta_path.exists():
            raise FileNotFoundError(f"not a session directory (no session.json): {self.path}")
        self.meta = json.loads(meta_path.read_text())
        if self.meta.get("format") != FORMAT:
            raise ValueError(f"{meta_path}: format is {self.meta.get('format')!r}, expected {FORMAT!r}")
        if self.meta.get("version") != VERSION:
            raise ValueError(f"{meta_path}: version {self.meta.get('version')} is not supported (expected {VERSION})")

    @property
    def sample_rate_hz(self) -> float:
        return float(self.meta["emg"]["sample_rate_hz"])

    def emg(self) -> tuple[float, np.ndarray]:
        """(t0_s, samples (n, 2) float32) — memory-mapped."""
        m = self.meta["emg"]
        p = self.path / m["file"]
        n_bytes = p.stat().st_size
        if n_bytes % 8:
            raise ValueError(f"{p}: size {n_bytes} is not a whole number of (flexor, extensor) float32 pairs")
        if n_bytes == 0:
            return float(m["t0_s"] or 0.0), np.zeros((0, 2), np.float32)
        data = np.memmap(p, dtype="<f4", mode="r").reshape(-1, 2)
        return float(m["t0_s"]), data

    def frames(self) -> list[tuple[float, Path]]:
        with open(self.path / self.meta["frames"]["index"], newline="") as fh:
            return [(float(r["t_s"]), self.path / r["file"]) for r in csv.DictReader(fh)]

    def distances(self) -> list[Ping]:
        out = []
        with open(self.path / self.meta["distances"]["file"], newline="") as fh:
            for r in csv.DictReader(fh):
                out.append(Ping(t_s=float(r["t_s"]), distance_m=float(r["distance_m"]) if r["distance_m"] else None,
                                echo_s=float(r["echo_s"]) if r["echo_s"] else None))
        return out

    def events(self) -> list[dict]:
        with open(self.path / self.meta["events"]["file"]) as fh:
            return [json.loads(line) for line in fh if line.strip()]


class ReplayEmg(EmgSource):
    """EMG of a session, block by block, with the recorded timestamps."""

    def __init__(self, session: Session | str | Path):
        self.session = session if isinstance(session, Session) else Session(session)
        self.sample_rate_hz = self.session.sample_rate_hz
        self._t0, self._data = self.session.emg()
        self._i = 0

    @property
    def remaining(self) -> int:
        return self._data.shape[0] - self._i

    def read(self, n: int) -> tuple[float, np.ndarray]:
        if n <= 0:
            raise ValueError(f"n must be positive, got {n}")
        if self._i + n > self._data.shape[0]:
            raise EOFError(f"replay: end of EMG ({self.remaining} samples left, {n} asked)")
        t = self._t0 + self._i / self.sample_rate_hz
        block = np.asarray(self._data[self._i:self._i + n])
        self._i += n
        return t, block


class _Timed:
    """Items with times; ``at(t)`` is the latest item at or before t (what a live device would give)."""

    def __init__(self, times: list[float]):
        self._times = np.asarray(times, dtype=np.float64)
        self._next = 0

    def _index_at(self, t_s: float) -> int:
        return int(np.searchsorted(self._times, t_s, side="right")) - 1


class ReplayFrames(FrameSource, _Timed):
    """Frames of a session. Without a clock, ``read()`` returns them in order; with ``clock`` (the
    replaying controller's time) it returns the next frame once its time has come, else None."""

    def __init__(self, session: Session | str | Path, clock: Optional[Callable[[], float]] = None):
        self.session = session if isinstance(session, Session) else Session(session)
        self._items = self.session.frames()
        self._clock = clock
        _Timed.__init__(self, [t for t, _ in self._items])

    def _load(self, i: int) -> Frame:
        import cv2

        t, p = self._items[i]
        img = cv2.imread(str(p), cv2.IMREAD_COLOR)
        if img is None:
            raise SourceError(f"replay: cannot read frame {p}")
        return Frame(t_s=t, image=img)

    def read(self) -> Optional[Frame]:
        if self._next >= len(self._items):
            return None
        if self._clock is not None and self._items[self._next][0] > self._clock() + 1e-9:
            return None
        f = self._load(self._next)
        self._next += 1
        return f

    def at(self, t_s: float) -> Optional[Frame]:
        i = self._index_at(t_s)
        return None if i < 0 else self._load(i)


class ReplayDistance(DistanceSource, _Timed):
    """Pings of a session: in order, or with ``clock`` the latest one recorded at or before it."""

    def __init__(self, session: Session | str | Path, clock: Optional[Callable[[], float]] = None):
        self.session = session if isinstance(session, Session) else Session(session)
        self._items = self.session.distances()
        self._clock = clock
        _Timed.__init__(self, [p.t_s for p in self._items])

    def read(self) -> Ping:
        if self._clock is not None:
            t = self._clock()
            p = self.at(t)
            return p if p is not None else Ping(t_s=t, distance_m=None)
        if self._next >= len(self._items):
            raise EOFError("replay: no more distances")
        p = self._items[self._next]
        self._next += 1
        return p

    def at(self, t_s: float) -> Optional[Ping]:
        i = self._index_at(t_s)
        return None if i < 0 else self._items[i]
