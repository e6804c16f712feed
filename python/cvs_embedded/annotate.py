"""Annotated output like the paper's Fig. 5: outline, the two axes, D, S, L and the grasp."""
from __future__ import annotations

import math

import cv2
import numpy as np

from .vision import Measurement

__all__ = ["annotate"]


def annotate(frame_bgr: np.ndarray, m: Measurement, mask: np.ndarray | None, grasp: str | None) -> np.ndarray:
    """Return a copy of ``frame_bgr`` with the detected target drawn on it."""
    out = np.ascontiguousarray(frame_bgr).copy()
    h, w = out.shape[:2]
    scale = max(0.4, w / 1000.0)
    thick = max(1, int(round(w / 400)))
    if mask is not None:
        contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
        cv2.drawContours(out, contours, -1, (0, 255, 0), thick)
    if m.found:
        cx, cy = m.centroid_px
        ux, uy = math.cos(m.angle_rad), math.sin(m.angle_rad)
        hl, hs = m.long_px / 2, m.short_px / 2
        p = lambda a, b: (int(round(a)), int(round(b)))  # noqa: E731
        cv2.line(out, p(cx - ux * hl, cy - uy * hl), p(cx + ux * hl, cy + uy * hl), (255, 80, 0), thick)
        cv2.line(out, p(cx + uy * hs, cy - ux * hs), p(cx - uy * hs, cy + ux * hs), (0, 200, 255), thick)
    sx, sy = m.seed_px
    cv2.drawMarker(out, (int(round(sx)), int(round(sy))), (255, 0, 255), cv2.MARKER_CROSS, int(12 * scale + 4), thick)
    lines = [f"D = {m.distance_m * 100:.1f} cm"]
    if m.found:
        lines += [f"S = {m.short_m * 100:.1f} cm", f"L = {m.long_m * 100:.1f} cm"]
    else:
        lines += [f"not found: {m.reason}"]
    lines.append(f"grasp: {grasp if grasp else '-'}")
    y = int(28 * scale + 6)
    for text in lines:
        cv2.putText(out, text, (8, y), cv2.FONT_HERSHEY_SIMPLEX, scale, (0, 0, 0), thick + 2, cv2.LINE_AA)
        cv2.putText(out, text, (8, y), cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 255, 255), thick, cv2.LINE_AA)
        y += int(30 * scale + 6)
    return out
