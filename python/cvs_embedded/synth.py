"""Synthetic test images: shaded shapes of known size on plain backgrounds, with sensor noise.

A flat silhouette of ``short_m`` × ``long_m`` metres is placed fronto-parallel at ``distance_m``
and projected with the pinhole model, so its true size in pixels is ``size_m * f / distance_m``.
Edges are anti-aliased by supersampling, then optical blur and sensor noise are applied; a red
laser spot marks the aim point. These images test the geometry of the pipeline; the 3-D scenes
of :mod:`cvs_embedded.sim` test it against perspective, shading and clutter.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from .vision import Camera

__all__ = ["SyntheticObject", "render"]


@dataclass(frozen=True)
class SyntheticObject:
    short_m: float
    long_m: float
    shape: str = "rect"          # "rect", "ellipse" or "cylinder" (a rectangle shaded like a cylinder)
    angle_deg: float = 0.0       # orientation of the long axis from the image x axis
    color_bgr: tuple[int, int, int] = (40, 90, 200)
    offset_px: tuple[float, float] = (0.0, 0.0)  # object centre relative to the image centre


def render(obj: SyntheticObject, distance_m: float, camera: Camera | None = None, *,
           wall_bgr: tuple[int, int, int] = (205, 210, 215), table_bgr: tuple[int, int, int] = (150, 160, 170),
           horizon: float | None = 0.62, noise_sigma: float = 2.0, blur_sigma: float = 0.7,
           laser: bool = True, laser_offset_px: tuple[float, float] = (0.0, 0.0),
           supersample: int = 4, seed: int = 0) -> np.ndarray:
    """Render one BGR frame (uint8, H × W × 3) of ``obj`` at ``distance_m``."""
    cam = camera or Camera()
    rng = np.random.default_rng(seed)
    w, h, s = cam.width, cam.height, supersample
    # background: wall above, table below a horizon line, with a gentle illumination gradient
    yy = (np.arange(h * s, dtype=np.float32) + 0.5) / s - 0.5
    xx = (np.arange(w * s, dtype=np.float32) + 0.5) / s - 0.5
    X, Y = np.meshgrid(xx, yy)
    img = np.empty((h * s, w * s, 3), np.float32)
    wall = np.array(wall_bgr, np.float32)
    table = np.array(table_bgr, np.float32)
    light = (1.0 - 0.08 * (X / w - 0.5) ** 2 - 0.05 * (Y / h))[..., None]
    if horizon is None:
        img[:] = wall * light
    else:
        below = (Y >= horizon * h)[..., None]
        img[:] = np.where(below, table, wall) * light
    # the object: pixel extents from the pinhole model
    cxo = cam.cx + obj.offset_px[0]
    cyo = cam.cy + obj.offset_px[1]
    a = math.radians(obj.angle_deg)
    ux, uy = math.cos(a), math.sin(a)
    du = (X - cxo) * ux + (Y - cyo) * uy          # along the long axis [px]
    dv = -(X - cxo) * uy + (Y - cyo) * ux         # along the short axis [px]
    # metric -> pixels along each axis direction (fx may differ from fy)
    long_px = obj.long_m * distance_m ** -1 / math.hypot(ux / cam.fx, uy / cam.fy)
    short_px = obj.short_m * distance_m ** -1 / math.hypot(-uy / cam.fx, ux / cam.fy)
    hu, hv = long_px / 2, short_px / 2
    if obj.shape == "ellipse":
        inside = (du / hu) ** 2 + (dv / hv) ** 2 <= 1.0
        shade = np.clip(1.0 - 0.35 * ((du / hu) ** 2 + (dv / hv) ** 2), 0.5, 1.0)
    elif obj.shape in ("rect", "cylinder"):
        inside = (np.abs(du) <= hu) & (np.abs(dv) <= hv)
        if obj.shape == "cylinder":
            t = np.clip(dv / hv, -1.0, 1.0)
            shade = 0.45 + 0.55 * np.sqrt(np.clip(1.0 - (t + 0.3) ** 2 / 1.69, 0.0, 1.0))
        else:
            shade = np.full_like(du, 0.95)
    else:
        raise ValueError(f"shape must be 'rect', 'ellipse' or 'cylinder', got {obj.shape!r}")
    col = np.array(obj.color_bgr, np.float32)
    img = np.where(inside[..., None], col * shade[..., None], img)
    if laser:
        lx = cam.cx + laser_offset_px[0]
        ly = cam.cy + laser_offset_px[1]
        r2 = (X - lx) ** 2 + (Y - ly) ** 2
        spot = np.exp(-r2 / (2 * 2.0 ** 2))[..., None]
        red = np.array([30.0, 40.0, 255.0], np.float32)
        img = img * (1 - spot) + red * spot
        core = (r2 < 1.0)[..., None]
        img = np.where(core, np.array([235.0, 235.0, 255.0], np.float32), img)
    # integrate over pixels (anti-aliasing), optics, sensor
    img = cv2.resize(img, (w, h), interpolation=cv2.INTER_AREA)
    if blur_sigma > 0:
        img = cv2.GaussianBlur(img, (0, 0), blur_sigma)
    if noise_sigma > 0:
        img = img + rng.normal(0.0, noise_sigma, img.shape).astype(np.float32)
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)
