"""The camera's sensor and optics: from linear radiance to the 8-bit BGR frame a webcam delivers.

Stages, in the order light meets them:

1. **Optics** -- a Gaussian lens PSF, a defocus disc whose diameter follows the thin-lens circle of
   confusion at the target's depth (the lens is focused at ``focus_m``), linear motion blur from the
   hand's angular velocity during the exposure, and a little veiling glare (the wide tail of the
   PSF, which puts a red halo around the laser spot).
2. **Auto exposure** -- exposure time and analogue gain chosen to bring the median of the frame to
   ``target_level`` of full scale (exposure first, up to ``max_exposure_s``, then gain), with a
   frame-to-frame wobble (``exposure_jitter``) as real AE loops hunt.
3. **Sensor** -- an RGGB Bayer mosaic, photo-electrons with shot noise, read noise, full-well
   clipping and a 10-bit ADC.
4. **ISP** -- demosaicing (OpenCV's bilinear Bayer conversion), white balance for the lamp, the sRGB
   tone curve, 8-bit quantisation and, optionally, JPEG compression.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

__all__ = ["SensorParams", "Capture", "capture"]


@dataclass(frozen=True)
class SensorParams:
    full_well_e: float = 5000.0
    read_noise_e: float = 5.0
    sensitivity_e: float = 460_000.0      # electrons per second per unit radiance at unit gain
    target_level: float = 0.40            # AE: median raw level / full scale
    max_exposure_s: float = 1 / 30
    min_exposure_s: float = 1 / 2000
    max_gain: float = 8.0
    exposure_jitter: float = 0.08         # std of log exposure, frame to frame
    adc_bits: int = 10
    bayer: bool = True
    psf_sigma_px: float = 0.55
    glare_fraction: float = 0.015
    glare_sigma_px: float = 7.0
    focus_m: float = 0.45
    aperture_m: float = 0.0022            # entrance pupil diameter (thin-lens defocus)
    jpeg_quality: int | None = None       # None = no compression
    wb_bgr: tuple[float, float, float] = (1.06 / 0.92, 1.06, 1.0)   # >= 1, so clipped raw stays 255

    def __post_init__(self) -> None:
        if self.jpeg_quality is not None and not 5 <= self.jpeg_quality <= 100:
            raise ValueError(f"jpeg_quality must be None or in [5, 100], got {self.jpeg_quality!r}")
        if self.full_well_e <= 0 or self.sensitivity_e <= 0:
            raise ValueError("full_well_e and sensitivity_e must be positive")
        if not 0 < self.target_level < 1:
            raise ValueError(f"target_level must be in (0, 1), got {self.target_level!r}")


@dataclass(frozen=True)
class Capture:
    image: np.ndarray       # (H, W, 3) uint8 BGR
    exposure_s: float
    gain: float
    blur_px: float          # motion blur length
    defocus_px: float       # circle of confusion diameter at the target


def _disc_kernel(diameter: float) -> np.ndarray:
    r = max(diameter / 2.0, 0.0)
    n = int(np.ceil(r)) * 2 + 3
    c = n // 2
    # supersampled disc coverage per tap
    ss = 8
    o = (np.arange(n * ss) + 0.5) / ss - 0.5 - c
    X, Y = np.meshgrid(o, o)
    inside = ((X * X + Y * Y) <= max(r, 0.35) ** 2).astype(np.float32)
    k = inside.reshape(n, ss, n, ss).mean(axis=(1, 3))
    return k / k.sum()


def _line_kernel(length: float, angle: float) -> np.ndarray:
    if length < 0.3:
        return np.ones((1, 1), np.float32)
    n = int(np.ceil(length)) + 3
    n += 1 - n % 2
    c = n // 2
    k = np.zeros((n, n), np.float32)
    steps = max(8, int(length * 8))
    for s in np.linspace(-length / 2, length / 2, steps):
        x = c + s * np.cos(angle)
        y = c + s * np.sin(angle)
        x0, y0 = int(np.floor(x)), int(np.floor(y))
        fx, fy = x - x0, y - y0
        for dy, wy in ((0, 1 - fy), (1, fy)):
            for dx, wx in ((0, 1 - fx), (1, fx)):
                if 0 <= y0 + dy < n and 0 <= x0 + dx < n:
                    k[y0 + dy, x0 + dx] += wx * wy
    return k / k.sum()


def _conv_full(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Full 2-D convolution of two small kernels (odd sizes stay centred)."""
    out = np.zeros((a.shape[0] + b.shape[0] - 1, a.shape[1] + b.shape[1] - 1), np.float32)
    for i in range(b.shape[0]):
        for j in range(b.shape[1]):
            if b[i, j] != 0:
                out[i:i + a.shape[0], j:j + a.shape[1]] += b[i, j] * a
    return out


def capture(radiance: np.ndarray, rng: np.random.Generator, params: SensorParams = SensorParams(), *,
            target_depth_m: float = 0.4, angular_velocity_px_s: tuple[float, float] = (0.0, 0.0),
            focal_px: float = 554.3) -> Capture:
    """Expose, read out and process one frame of linear ``radiance`` (H, W, 3 float32 BGR)."""
    p = params
    rad = np.ascontiguousarray(radiance, dtype=np.float32)
    h, w = rad.shape[:2]
    # 2. auto exposure on the scene luminance (before optics: the glare is tiny)
    lum = float(np.median(rad[::4, ::4].mean(axis=2)))
    want = p.target_level * p.full_well_e / max(lum, 1e-6) / p.sensitivity_e  # seconds at unit gain
    want *= float(np.exp(rng.normal(0.0, p.exposure_jitter)))
    exposure = min(max(want, p.min_exposure_s), p.max_exposure_s)
    gain = min(max(want / exposure, 1.0), p.max_gain)
    # 1. optics
    coc = p.aperture_m * focal_px * abs(1.0 / max(target_depth_m, 1e-3) - 1.0 / p.focus_m)
    vx, vy = angular_velocity_px_s
    blur_len = float(np.hypot(vx, vy) * exposure)
    k = _disc_kernel(coc)
    g = cv2.getGaussianKernel(int(np.ceil(p.psf_sigma_px * 3)) * 2 + 1, p.psf_sigma_px).astype(np.float32)
    k = _conv_full(k, g @ g.T)
    if blur_len >= 0.3:
        k = _conv_full(k, _line_kernel(blur_len, float(np.arctan2(vy, vx))))
    k /= k.sum()
    img = cv2.filter2D(rad, -1, k, borderType=cv2.BORDER_REFLECT)
    if p.glare_fraction > 0:
        img = (1 - p.glare_fraction) * img + p.glare_fraction * cv2.GaussianBlur(img, (0, 0), p.glare_sigma_px)
    # 3. sensor: Bayer RGGB (R at even rows / even cols), electrons, noise, clipping, ADC
    e = img * np.float32(p.sensitivity_e * exposure)
    if p.bayer:
        raw = np.empty((h, w), np.float32)
        raw[0::2, 0::2] = e[0::2, 0::2, 2]
        raw[0::2, 1::2] = e[0::2, 1::2, 1]
        raw[1::2, 0::2] = e[1::2, 0::2, 1]
        raw[1::2, 1::2] = e[1::2, 1::2, 0]
    else:
        raw = e
    raw = np.minimum(raw, p.full_well_e * 4)
    raw = raw + np.sqrt(np.maximum(raw, 0.0)) * rng.standard_normal(raw.shape, dtype=np.float32)
    raw = raw + np.float32(p.read_noise_e) * rng.standard_normal(raw.shape, dtype=np.float32)
    raw = np.clip(raw, 0.0, p.full_well_e) * np.float32(gain / p.full_well_e)
    levels = float(2**p.adc_bits - 1)
    raw = np.round(np.clip(raw, 0.0, 1.0) * levels) / levels
    # 4. ISP
    if p.bayer:
        r16 = (raw * 65535.0).astype(np.uint16)
        # OpenCV names Bayer patterns after the 2x2 block starting at (1, 1): RGGB at (0, 0) is "BG"
        bgr = cv2.cvtColor(r16, cv2.COLOR_BayerBG2BGR).astype(np.float32) / 65535.0
    else:
        bgr = raw
    bgr = np.clip(bgr * np.asarray(p.wb_bgr, np.float32), 0.0, 1.0)
    srgb = np.where(bgr <= 0.0031308, 12.92 * bgr, 1.055 * np.power(bgr, 1 / 2.4) - 0.055)
    out = np.clip(np.round(srgb * 255.0), 0, 255).astype(np.uint8)
    if p.jpeg_quality is not None:
        ok, buf = cv2.imencode(".jpg", out, [cv2.IMWRITE_JPEG_QUALITY, int(p.jpeg_quality)])
        if ok:
            out = cv2.imdecode(buf, cv2.IMREAD_COLOR)
    return Capture(np.ascontiguousarray(out), exposure, gain, blur_len, coc)
