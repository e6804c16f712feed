"""Procedural, tileable surface textures (linear BGR albedo images) for the table and the wall.

Each texture is an image with a metric texel size; :meth:`Texture.sample` looks it up with
bilinear interpolation and wraps around, so it tiles over an infinite plane. Textures are built
from filtered noise with a seed, so a scene is reproducible.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

__all__ = ["Texture", "make_texture", "TEXTURE_KINDS"]


@dataclass(frozen=True)
class Texture:
    image: np.ndarray        # (h, w, 3) float32 linear BGR albedo
    texel_m: float           # size of one texel on the surface [m]

    def sample(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Albedo at surface coordinates ``u, v`` [m] -> (N, 3) float32."""
        h, w = self.image.shape[:2]
        x = np.asarray(u, dtype=np.float64) / self.texel_m
        y = np.asarray(v, dtype=np.float64) / self.texel_m
        x0 = np.floor(x)
        y0 = np.floor(y)
        fx = (x - x0).astype(np.float32)[:, None]
        fy = (y - y0).astype(np.float32)[:, None]
        xi = x0.astype(np.int64) % w
        yi = y0.astype(np.int64) % h
        xj = (xi + 1) % w
        yj = (yi + 1) % h
        img = self.image
        top = img[yi, xi] * (1 - fx) + img[yi, xj] * fx
        bot = img[yj, xi] * (1 - fx) + img[yj, xj] * fx
        return top * (1 - fy) + bot * fy


def _blur_wrap(img: np.ndarray, ksize: tuple[int, int], sigma: float, borderType: int = 0) -> np.ndarray:  # noqa: D401
    """Gaussian blur with wrap-around borders (so the texture tiles seamlessly)."""
    k = ksize[0] if ksize[0] > 0 else int(6 * sigma) | 1
    pad = k // 2 + 1
    widths = ((pad, pad), (pad, pad)) + (((0, 0),) if img.ndim == 3 else ())
    p = np.pad(img, widths, mode="wrap")
    out = cv2.GaussianBlur(p, (k, k), sigma)
    return out[pad:-pad, pad:-pad]


def _noise(rng: np.random.Generator, size: int, sigma_px: float) -> np.ndarray:
    """Tileable smooth noise in [0, 1] (Gaussian-filtered white noise with wrap-around)."""
    n = rng.standard_normal((size, size)).astype(np.float32)
    k = int(6 * sigma_px) | 1
    n = _blur_wrap(n, (k, k), sigma_px)
    n -= n.min()
    n /= max(float(n.max()), 1e-6)
    return n


def _mix(a, b, t: np.ndarray) -> np.ndarray:
    a = np.asarray(a, np.float32)
    b = np.asarray(b, np.float32)
    return a * (1 - t[..., None]) + b * t[..., None]


def _wood(rng, size, texel):
    yy, xx = np.mgrid[0:size, 0:size].astype(np.float32)
    warp = _noise(rng, size, 40) * 30 + _noise(rng, size, 6) * 3
    period_px = rng.uniform(0.006, 0.012) / texel
    period_px = size / max(1, round(size / period_px))
    ring = 0.5 + 0.5 * np.sin(2 * np.pi * (yy + warp) / period_px)
    ring = ring ** 3
    fine = _noise(rng, size, 1.2)
    base = np.array(rng.choice([[0.16, 0.30, 0.45], [0.10, 0.20, 0.34], [0.22, 0.36, 0.50]]), np.float32)
    dark = base * rng.uniform(0.45, 0.65)
    img = _mix(base, dark, np.clip(0.7 * ring + 0.3 * fine, 0, 1))
    return img


def _check(rng, size, texel):
    period = rng.uniform(0.02, 0.05) / texel
    yy, xx = np.mgrid[0:size, 0:size].astype(np.float32)
    # wrap-consistent period
    period = size / max(1, round(size / period))
    a = (np.sin(2 * np.pi * xx / period) > 0).astype(np.float32)
    b = (np.sin(2 * np.pi * yy / period) > 0).astype(np.float32)
    c1 = np.array(rng.uniform(0.05, 0.7, 3), np.float32)
    c2 = np.array([0.75, 0.75, 0.72], np.float32)
    t = 0.5 * a + 0.5 * b
    img = _mix(c2, c1, t)
    img = _blur_wrap(img, (3, 3), 0.6)
    return img


def _wallpaper(rng, size, texel):
    n = _noise(rng, size, rng.uniform(4, 10))
    blobs = _blur_wrap((n > 0.55).astype(np.float32), (5, 5), 1.0)
    c1 = np.array(rng.uniform(0.35, 0.75, 3), np.float32)
    c2 = c1 * rng.uniform(0.3, 0.6) + np.array(rng.uniform(0, 0.2, 3), np.float32)
    img = _mix(c1, c2, blobs)
    yy, xx = np.mgrid[0:size, 0:size].astype(np.float32)
    period = size / max(1, round(size / (rng.uniform(0.03, 0.08) / texel)))
    stripe = (np.sin(2 * np.pi * xx / period) > 0.85).astype(np.float32)
    stripe = _blur_wrap(stripe, (3, 3), 0.7)
    return _mix(img, c2 * 0.6, stripe * 0.8)


def _marble(rng, size, texel):
    n = 0.6 * _noise(rng, size, 25) + 0.3 * _noise(rng, size, 5) + 0.1 * _noise(rng, size, 1.0)
    veins = np.abs(np.sin(12 * n)) ** 0.3
    c1 = np.array(rng.uniform(0.45, 0.8, 3), np.float32)
    return _mix(c1 * 0.45, c1, veins)


def _print(rng, size, texel):
    """Newspaper-like: rows of dark dashes (text) on light paper."""
    img = np.full((size, size, 3), 0.72, np.float32)
    line_h = max(2, int(round(0.004 / texel)))
    gap = max(1, int(round(0.003 / texel)))
    y = 0
    while y + line_h < size:
        x = 0
        while x < size:
            wlen = int(rng.integers(2, 7)) * line_h
            img[y:y + line_h, x:min(size, x + wlen)] = 0.12
            x += wlen + line_h
        y += line_h + gap
    return _blur_wrap(img, (3, 3), 0.6)


_MAKERS = {"wood": _wood, "check": _check, "wallpaper": _wallpaper, "marble": _marble, "print": _print}
TEXTURE_KINDS = tuple(_MAKERS)


def make_texture(kind: str, rng: np.random.Generator, *, texel_m: float = 0.0015, size: int = 768) -> Texture:
    """A tileable texture of ``kind`` (one of :data:`TEXTURE_KINDS`)."""
    if kind not in _MAKERS:
        raise ValueError(f"texture kind must be one of {', '.join(TEXTURE_KINDS)}, got {kind!r}")
    img = _MAKERS[kind](rng, size, texel_m)
    return Texture(np.clip(img, 0.0, 1.0).astype(np.float32), texel_m)
