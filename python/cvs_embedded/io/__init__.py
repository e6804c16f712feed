"""Input backends behind small interfaces: DAQ (nidaqmx, optional), camera (cv2), simulated
virtual users, and record/replay of whole sessions. See :mod:`cvs_embedded.io.base`."""
from __future__ import annotations

from .base import DistanceSource, EmgSource, Frame, FrameSource, Ping, SourceError, echo_to_distance_m

__all__ = ["DistanceSource", "EmgSource", "Frame", "FrameSource", "Ping", "SourceError", "echo_to_distance_m"]
