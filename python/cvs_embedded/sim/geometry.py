"""Solid primitives and vectorised ray casting.

World frame: X to the right, Y up (the table is the plane Y = 0), Z forward, away from the user.
Every primitive is a canonical solid in its own local frame (a frustum or cylinder along local y
from y = 0 to y = h, an axis-aligned box centred on the origin, a sphere centred on the origin)
placed by a rigid transform ``p_world = R @ p_local + t``. Rays are batches of float arrays
(struct of arrays); an origin may be a scalar triple shared by all rays (camera rays).

``intersect`` returns, for every ray, the nearest hit distance (``inf`` for a miss), the world
normal, the local hit point (for label bands) and a face index (for edge-aware shading IDs).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

EPS = 1e-6

__all__ = [
    "Material",
    "Primitive",
    "Frustum",
    "Box",
    "Sphere",
    "Hits",
    "rot_x",
    "rot_y",
    "rot_z",
    "cast",
]


def rot_x(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]], dtype=np.float64)


def rot_y(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]], dtype=np.float64)


def rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], dtype=np.float64)


@dataclass(frozen=True)
class Material:
    """Surface optics (linear BGR albedo in [0, 1]) and acoustics.

    ``bands`` paints label stripes: ``(axis, lo, hi, bgr)`` with ``axis`` 0/1/2 = local x/y/z and
    ``lo``/``hi`` in local metres. ``sonar`` is the acoustic reflection coefficient (0..1) and
    ``sonar_rough`` the fraction of echo energy scattered diffusely rather than specularly.
    """

    bgr: tuple[float, float, float] = (0.5, 0.5, 0.5)
    specular: float = 0.08
    shininess: float = 40.0
    bands: tuple[tuple[int, float, float, tuple[float, float, float]], ...] = ()
    sonar: float = 0.9
    sonar_rough: float = 0.05


@dataclass
class Primitive:
    """Base class: a solid placed by ``R`` (3x3) and ``t`` (3,), belonging to object ``obj_id``."""

    material: Material
    R: np.ndarray = field(default_factory=lambda: np.eye(3))
    t: np.ndarray = field(default_factory=lambda: np.zeros(3))
    obj_id: int = 0

    # bounding sphere in world coordinates (centre, radius), filled by subclasses
    def bound(self) -> tuple[np.ndarray, float]:  # pragma: no cover - abstract
        raise NotImplementedError

    def _local(self, o: Sequence, d: Sequence) -> tuple:
        Rt = [[float(v) for v in row] for row in self.R.T]
        tt = [float(v) for v in self.t]
        ox, oy, oz = (o[0] - tt[0], o[1] - tt[1], o[2] - tt[2])
        lo = [Rt[i][0] * ox + Rt[i][1] * oy + Rt[i][2] * oz for i in range(3)]
        ld = [Rt[i][0] * d[0] + Rt[i][1] * d[1] + Rt[i][2] * d[2] for i in range(3)]
        return lo, ld

    def _world_normal(self, n: Sequence) -> list:
        R = [[float(v) for v in row] for row in self.R]
        return [R[i][0] * n[0] + R[i][1] * n[1] + R[i][2] * n[2] for i in range(3)]

    def _centre_local(self) -> tuple[float, float, float]:
        return (0.0, 0.0, 0.0)

    def hit_local(self, lo: list, ld: list, tmin):  # pragma: no cover - abstract
        """(t, local normal, face index) of rays in local coordinates; hits need t > tmin."""
        raise NotImplementedError

    def intersect(self, o: Sequence, d: Sequence):
        lo, ld = self._local(o, d)
        # move each origin along its ray to the point nearest the solid's centre, so that the
        # quadratics are solved with small numbers (float32 would lose a small solid far away)
        c = self._centre_local()
        dd = ld[0] * ld[0] + ld[1] * ld[1] + ld[2] * ld[2]
        t0 = ((c[0] - lo[0]) * ld[0] + (c[1] - lo[1]) * ld[1] + (c[2] - lo[2]) * ld[2]) / dd
        shifted = [lo[i] + t0 * ld[i] for i in range(3)]
        t, n, face = self.hit_local(shifted, ld, EPS - t0)
        t = t + t0
        return t, self._world_normal(n), [lo[i] + t * ld[i] for i in range(3)], face


def _where_t(t: np.ndarray, tmin) -> np.ndarray:
    return np.where(np.isfinite(t) & (t > tmin), t, np.inf)


@dataclass
class Frustum(Primitive):
    """A solid of revolution about local y: radius r0 at y = 0 to r1 at y = h, with flat caps."""

    r0: float = 0.05
    r1: float = 0.05
    h: float = 0.1
    cap_bottom: bool = True
    cap_top: bool = True

    def _centre_local(self):
        return (0.0, self.h / 2, 0.0)

    def bound(self):
        c = self.R @ np.array([0.0, self.h / 2, 0.0]) + self.t
        return c, float(np.hypot(max(self.r0, self.r1), self.h / 2))

    def hit_local(self, lo, ld, tmin):
        ox, oy, oz = lo
        dx, dy, dz = ld
        k = (self.r1 - self.r0) / self.h
        ro = self.r0 + k * oy
        a = dx * dx + dz * dz - (k * k) * dy * dy
        b = 2.0 * (ox * dx + oz * dz - k * dy * ro)
        c = ox * ox + oz * oz - ro * ro
        with np.errstate(divide="ignore", invalid="ignore"):
            disc = b * b - 4 * a * c
            sq = np.sqrt(np.maximum(disc, 0))
            inv = 0.5 / np.where(np.abs(a) > 1e-12, a, np.nan)
            t1 = (-b - sq) * inv
            t2 = (-b + sq) * inv
            ok = disc >= 0
            y1 = oy + t1 * dy
            y2 = oy + t2 * dy
            t1 = np.where(ok & (y1 >= 0) & (y1 <= self.h), _where_t(t1, tmin), np.inf)
            t2 = np.where(ok & (y2 >= 0) & (y2 <= self.h), _where_t(t2, tmin), np.inf)
            ts = np.minimum(t1, t2)
            best = ts
            face = np.zeros(np.shape(ts), dtype=np.int8)
            for yc, rc, flag, fid in ((0.0, self.r0, self.cap_bottom, 1), (self.h, self.r1, self.cap_top, 2)):
                if not flag:
                    continue
                tc = (yc - oy) / dy
                px = ox + tc * dx
                pz = oz + tc * dz
                tc = np.where(px * px + pz * pz <= rc * rc, _where_t(tc, tmin), np.inf)
                better = tc < best
                best = np.where(better, tc, best)
                face = np.where(better, fid, face)
        px = ox + best * dx
        py = oy + best * dy
        pz = oz + best * dz
        side = face == 0
        rr = self.r0 + k * py
        nx = np.where(side, px, 0.0)
        ny = np.where(side, -k * rr, np.where(face == 1, -1.0, 1.0))
        nz = np.where(side, pz, 0.0)
        norm = np.sqrt(nx * nx + ny * ny + nz * nz)
        norm = np.where(norm > 0, norm, 1.0)
        return best, [nx / norm, ny / norm, nz / norm], face


@dataclass
class Box(Primitive):
    """An axis-aligned box in local coordinates, centred on the local origin."""

    half: tuple[float, float, float] = (0.05, 0.05, 0.05)

    def bound(self):
        return self.t.copy(), float(np.linalg.norm(self.half))

    def hit_local(self, lo, ld, tmin):
        tnear = None
        tfar = None
        axis = None
        sign = None
        with np.errstate(divide="ignore", invalid="ignore"):
            for i in range(3):
                d = ld[i]
                d = np.where(np.abs(d) < 1e-12, 1e-12, d)
                ta = (-self.half[i] - lo[i]) / d
                tb = (self.half[i] - lo[i]) / d
                t_lo = np.minimum(ta, tb)
                t_hi = np.maximum(ta, tb)
                if tnear is None:
                    tnear, tfar = t_lo, t_hi
                    axis = np.zeros(np.shape(t_lo), dtype=np.int8)
                else:
                    upd = t_lo > tnear
                    axis = np.where(upd, i, axis)
                    tnear = np.maximum(tnear, t_lo)
                    tfar = np.minimum(tfar, t_hi)
        hit = (tnear <= tfar) & (tnear > tmin)
        t = np.where(hit, tnear, np.inf)
        dsel = np.choose(axis, ld)
        sign = np.where(dsel > 0, -1.0, 1.0)
        n = [np.where(axis == i, sign, 0.0) for i in range(3)]
        face = (axis * 2 + (sign > 0)).astype(np.int8)
        return t, n, face


@dataclass
class Sphere(Primitive):
    radius: float = 0.03

    def bound(self):
        return self.t.copy(), self.radius

    def hit_local(self, lo, ld, tmin):
        ox, oy, oz = lo
        dx, dy, dz = ld
        b = ox * dx + oy * dy + oz * dz
        c = ox * ox + oy * oy + oz * oz - self.radius**2
        a = dx * dx + dy * dy + dz * dz
        disc = b * b - a * c
        sq = np.sqrt(np.maximum(disc, 0))
        t1 = _where_t((-b - sq) / a, tmin)
        t2 = _where_t((-b + sq) / a, tmin)
        t = np.where(disc >= 0, np.minimum(t1, t2), np.inf)
        px, py, pz = ox + t * dx, oy + t * dy, oz + t * dz
        r = self.radius
        return t, [px / r, py / r, pz / r], np.zeros(np.shape(t), dtype=np.int8)


@dataclass
class Hits:
    """Nearest hits of a ray batch. ``prim`` is the primitive index (-1 = no primitive)."""

    t: np.ndarray
    n: list
    local: list
    face: np.ndarray
    prim: np.ndarray


def _bound_mask(o, d, centre: np.ndarray, radius: float, tmax: np.ndarray | None) -> np.ndarray:
    """Rays that can touch the bounding sphere (before ``tmax``)."""
    cx, cy, cz = (float(v) for v in centre)
    ocx, ocy, ocz = cx - o[0], cy - o[1], cz - o[2]
    b = ocx * d[0] + ocy * d[1] + ocz * d[2]
    c2 = ocx * ocx + ocy * ocy + ocz * ocz
    perp2 = c2 - b * b
    radius = float(radius)
    m = (perp2 <= radius * radius) & (b + radius > 0)
    if tmax is not None:
        m &= (b - radius) < tmax
    return np.asarray(m)


def cast(prims: Sequence[Primitive], o: Sequence, d: Sequence, tmax: np.ndarray | None = None,
         need_surface: bool = True, candidates: Sequence[np.ndarray | None] | None = None) -> Hits:
    """Nearest hit of each ray among ``prims``; ``tmax`` limits the search (shadow rays).

    ``candidates[k]``, when given, lists the only rays that may meet primitive ``k`` (a
    conservative screen-space cull); ``None`` means all rays.
    """
    n_rays = np.shape(d[0])[0]
    t_best = np.full(n_rays, np.inf, dtype=np.float32) if tmax is None else np.array(tmax, dtype=np.float32)
    prim = np.full(n_rays, -1, dtype=np.int16)
    nrm = [np.zeros(n_rays, np.float32) for _ in range(3)] if need_surface else []
    loc = [np.zeros(n_rays, np.float32) for _ in range(3)] if need_surface else []
    face = np.zeros(n_rays, np.int8)
    scalar_o = np.ndim(o[0]) == 0
    for pi, p in enumerate(prims):
        c, r = p.bound()
        cand = None if candidates is None else candidates[pi]
        if cand is not None and cand.size == 0:
            continue
        if cand is None:
            m = _bound_mask(o, d, c, r * 1.0001 + 1e-6, t_best)
            idx = np.flatnonzero(m)
        else:
            oc = o if scalar_o else [o[i][cand] for i in range(3)]
            dc = [d[i][cand] for i in range(3)]
            m = _bound_mask(oc, dc, c, r * 1.0001 + 1e-6, t_best[cand])
            idx = cand[m]
        if idx.size == 0:
            continue
        oo = o if scalar_o else [o[i][idx] for i in range(3)]
        dd = [d[i][idx] for i in range(3)]
        with np.errstate(all="ignore"):
            t, n, lp, f = p.intersect(oo, dd)
        better = t < t_best[idx]
        if not np.any(better):
            continue
        sel = idx[better]
        t_best[sel] = t[better]
        prim[sel] = pi
        face[sel] = f[better]
        if need_surface:
            for i in range(3):
                nrm[i][sel] = n[i][better]
                loc[i][sel] = lp[i][better]
    if tmax is not None:
        t_best = np.where(prim >= 0, t_best, np.inf).astype(np.float32)
    return Hits(t=t_best, n=nrm, local=loc, face=face, prim=prim)
