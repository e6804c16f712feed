"""The SRF04 ultrasound ranger, simulated on the scene's geometry.

The SRF04 (Devantech) sends an 8-cycle 40 kHz burst and raises its echo line until the first
echo that its receiver detects; the pulse width is the round-trip time (about 58 us per cm), and the
line drops after about 36 ms when nothing was heard. This model reproduces what matters for the
paper's errors:

* **the beam**: a cone about the sensor's axis with a Gaussian two-way (transmit x receive)
  amplitude pattern, ``beam_width_deg`` wide at -6 dB; rays are cast over the cone;
* **echoes**: each ray's first surface returns energy ``g(theta)^2 * sigma(incidence) * dOmega / r^2``
  with a backscatter law that is mostly specular (smooth surfaces are mirrors at 8.6 mm wavelength,
  so only surfaces facing the sensor return much) plus a diffuse part (``sonar_rough`` of the
  material); rays that glance off the table are traced once more, which gives the strong
  dihedral echoes of table-object and table-wall corners;
* **detection**: the energies are binned by range, convolved with the burst envelope, and the first
  time the envelope exceeds ``threshold`` after the blanking time is the reading -- so a small or
  round target that returns too little is missed and a nearer object, the table corner or the wall
  wins; a weak echo crosses the threshold later in its burst, so weak targets read long;
* **timing**: detection on a carrier cycle (25 us = 4.3 mm), jitter ``timing_noise_us``, speed of
  sound from the air temperature, range limits of 3 cm to 3 m, the 36 ms timeout.

``ideal=True`` returns the true distance from the camera to the target's front surface along the
optical axis instead.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .scene import TABLE, WALL, Pose, Scene, trace

__all__ = ["SRF04", "Echo", "speed_of_sound"]


def speed_of_sound(temp_c: float) -> float:
    return 331.3 * float(np.sqrt(1.0 + temp_c / 273.15))


@dataclass(frozen=True)
class Echo:
    """One ranging. ``distance_m`` is None when nothing was detected (timeout)."""

    distance_m: float | None
    pulse_us: float            # echo pulse width (36000 on a timeout)
    obj_id: int                # what produced the detected echo (-1 unknown / none)
    energy: float              # peak envelope of the detected echo, in units of the threshold


@dataclass(frozen=True)
class SRF04:
    """SRF04 parameters; ``offset_cam`` is the transducers' position in camera coordinates [m]."""

    beam_width_deg: float = 55.0          # full width at -6 dB (two-way amplitude)
    threshold: float = 1.0                # detection threshold (envelope units)
    # Calibration of gain against threshold (plain scene, hand at 8 cm, no speckle): the table seen
    # at grazing incidence peaks at ~0.3 and never fires on its own; at 0.5 m Rubber 1 and the
    # tennis ball peak at ~1.0 (missed about half the time), the pens at 1.6-1.9, the bottles and
    # boxes at 3-7; the wall-table corner behind them at ~8.
    gain: float = 75.0                    # scales echo energy into envelope units
    speckle: float = 0.5                  # std of log energy per ray (interference), per ranging
    min_range_m: float = 0.03
    max_range_m: float = 3.0
    timeout_us: float = 36_000.0
    us_per_cm: float = 58.0               # the conversion the host applies to the pulse width
    temp_c: float = 20.0                  # actual air temperature (the conversion assumes ~20 C)
    carrier_hz: float = 40_000.0
    burst_cycles: int = 8
    timing_noise_us: float = 8.0
    specular_lobe_deg: float = 9.0        # width of the specular backscatter lobe
    n_rays: int = 5000
    offset_cam: tuple[float, float, float] = (0.03, 0.0, -0.005)

    def __post_init__(self) -> None:
        if not 1.0 <= self.beam_width_deg <= 170.0:
            raise ValueError(f"beam_width_deg must be in [1, 170], got {self.beam_width_deg!r}")
        if self.threshold <= 0 or self.n_rays < 50:
            raise ValueError("threshold must be positive and n_rays at least 50")

    # ------------------------------------------------------------------------------------------
    def _directions(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, float]:
        """Unit directions (camera frame) over the cone, their off-axis angles and dOmega."""
        half = np.radians(self.beam_width_deg / 2)
        cap = min(np.pi / 2 * 0.98, 1.8 * half)          # beyond this the two-way gain is < 1e-4
        n = self.n_rays
        i = np.arange(n) + rng.random()                  # dithered Fibonacci spiral on the cap
        cos_t = 1.0 - (1.0 - np.cos(cap)) * (i / n)
        sin_t = np.sqrt(1.0 - cos_t**2)
        phi = i * np.pi * (3.0 - np.sqrt(5.0)) + rng.random() * 2 * np.pi
        d = np.stack([sin_t * np.cos(phi), sin_t * np.sin(phi), cos_t], axis=1)
        d_omega = 2 * np.pi * (1.0 - np.cos(cap)) / n
        return d, np.arccos(np.clip(cos_t, -1, 1)), d_omega

    def _gain2(self, theta: np.ndarray) -> np.ndarray:
        """Two-way energy pattern: amplitude 0.5 (-6 dB) at half the beam width."""
        half = np.radians(self.beam_width_deg / 2)
        amp = np.exp(-np.log(2.0) * (theta / half) ** 2)
        return amp**2

    def _backscatter(self, cos_inc: np.ndarray, rough: np.ndarray) -> np.ndarray:
        inc = np.arccos(np.clip(cos_inc, 0.0, 1.0))
        lobe = np.radians(self.specular_lobe_deg)
        spec = np.exp(-(inc / lobe) ** 2) / (np.pi * lobe**2)
        return rough * np.clip(cos_inc, 0.0, 1.0) / np.pi + (1.0 - rough) * spec

    def _materials(self, scene: Scene, sid: np.ndarray):
        refl = np.empty(sid.shape, np.float64)
        rough = np.empty(sid.shape, np.float64)
        for s_id, surf in ((TABLE, scene.table), (WALL, scene.wall)):
            m = sid == s_id
            refl[m] = surf.sonar
            rough[m] = surf.sonar_rough
        for k, p in enumerate(scene.prims):
            m = sid == k + 2
            refl[m] = p.material.sonar
            rough[m] = p.material.sonar_rough
        return refl, rough

    def echoes(self, scene: Scene, pose: Pose, rng: np.random.Generator):
        """Per-ray echo contributions: (range [m], energy, object id)."""
        d_cam, theta, d_omega = self._directions(rng)
        o = pose.to_world(np.asarray(self.offset_cam))
        dw = (pose.R @ d_cam.T).astype(np.float32)
        d = [dw[0], dw[1], dw[2]]
        of = tuple(float(v) for v in o)
        t, sid, hits = trace(scene, of, d)
        ok = np.isfinite(t)
        n = [np.zeros_like(d[0]) for _ in range(3)]
        for s_id, normal in ((TABLE, (0.0, 1.0, 0.0)), (WALL, (0.0, 0.0, -1.0))):
            m = sid == s_id
            for i in range(3):
                n[i][m] = normal[i]
        pm = sid >= 2
        for i in range(3):
            n[i][pm] = hits.n[i][pm]
        cos_inc = -(n[0] * d[0] + n[1] * d[1] + n[2] * d[2])
        refl, rough = self._materials(scene, sid)
        g2 = self._gain2(theta)
        e1 = g2 * refl * self._backscatter(cos_inc, rough) * d_omega / np.maximum(t, 1e-3) ** 2
        obj_tab = np.array([TABLE, WALL] + [p.obj_id for p in scene.prims])
        obj = np.where(sid >= 0, obj_tab[np.maximum(sid, 0)], -1)
        ranges = [t[ok]]
        energies = [e1[ok]]
        objs = [obj[ok]]
        # second bounce off the table: mirror the ray and trace on (dihedral corners)
        tb = np.flatnonzero(ok & (sid == TABLE))
        if tb.size:
            P = [of[i] + t[tb] * d[i][tb] for i in range(3)]
            P[1] = P[1] + np.float32(1e-4)
            d2 = [d[0][tb], -d[1][tb], d[2][tb]]
            t2, sid2, hits2 = trace(scene, P, d2)
            ok2 = np.isfinite(t2) & (sid2 != TABLE)
            n2 = [np.zeros_like(t2) for _ in range(3)]
            m_w = sid2 == WALL
            n2[2][m_w] = -1.0
            pm2 = sid2 >= 2
            for i in range(3):
                n2[i][pm2] = hits2.n[i][pm2]
            cos2 = -(n2[0] * d2[0] + n2[1] * d2[1] + n2[2] * d2[2])
            # a vertical face and the table form a dihedral corner: the ray that bounces off both
            # returns to the sensor whenever the face squarely faces the ray's horizontal direction
            hlen = np.sqrt(d2[0] ** 2 + d2[2] ** 2) * np.sqrt(np.maximum(1.0 - n2[1] ** 2, 1e-12))
            cos_h = -(n2[0] * d2[0] + n2[2] * d2[2]) / np.maximum(hlen, 1e-9)
            vertical = np.abs(n2[1]) < 0.3
            cos2 = np.where(vertical, np.maximum(cos2, cos_h), cos2)
            refl2, rough2 = self._materials(scene, sid2)
            r1 = scene.table.sonar * (1.0 - scene.table.sonar_rough)
            e2 = g2[tb] * r1 * refl2 * self._backscatter(cos2, rough2) * d_omega / np.maximum(t[tb] + t2, 1e-3) ** 2
            ranges.append((t[tb] + t2)[ok2])
            energies.append(e2[ok2])
            objs.append(np.where(sid2 >= 0, obj_tab[np.maximum(sid2, 0)], -1)[ok2])
        return np.concatenate(ranges), np.concatenate(energies), np.concatenate(objs)

    def measure(self, scene: Scene, pose: Pose, rng: np.random.Generator) -> Echo:
        """One SRF04 ranging from ``pose`` (the camera's pose; the sensor is at ``offset_cam``)."""
        r, e, objs = self.echoes(scene, pose, rng)
        if self.speckle > 0:
            e = e * rng.lognormal(0.0, self.speckle, e.shape)
        c_true = speed_of_sound(self.temp_c)
        cycle_s = 1.0 / self.carrier_hz
        n_bins = int(self.timeout_us * 1e-6 / cycle_s) + self.burst_cycles * 2 + 2
        tof = 2.0 * r / c_true
        b = np.floor(tof / cycle_s).astype(np.int64)
        keep = (b >= 0) & (b < n_bins)
        hist = np.bincount(b[keep], weights=e[keep] * self.gain, minlength=n_bins)
        # the burst envelope: rings up over the burst, then decays as long again
        nb = self.burst_cycles
        env = np.concatenate([np.arange(1, nb + 1) / nb, np.arange(nb, 0, -1) / nb]) ** 2
        energy = np.convolve(hist, env)[:n_bins]
        amp = np.sqrt(energy)
        blank = int(np.ceil(2 * self.min_range_m / c_true / cycle_s))
        above = np.flatnonzero(amp[blank:] >= self.threshold)
        if above.size == 0:
            return Echo(None, self.timeout_us, -1, float(amp.max() / self.threshold))
        k = int(above[0]) + blank
        t_us = (k + 1) * cycle_s * 1e6 + rng.normal(0.0, self.timing_noise_us)
        if t_us >= self.timeout_us:
            return Echo(None, self.timeout_us, -1, 0.0)
        dist = t_us / self.us_per_cm / 100.0
        # which object dominated the bins that fired
        lo = max(0, k - 2 * nb)
        sel = keep & (b >= lo) & (b <= k)
        src = -1
        if np.any(sel):
            w = np.bincount(np.where(objs[sel] < 0, 0, objs[sel] + 1), weights=e[sel])
            src = int(np.argmax(w)) - 1
        if not self.min_range_m <= dist <= self.max_range_m:
            return Echo(None, t_us, src, float(amp[k] / self.threshold))
        return Echo(float(dist), float(t_us), src, float(amp[k:k + 2 * nb].max() / self.threshold))
