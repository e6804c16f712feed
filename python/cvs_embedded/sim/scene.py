"""A 3-D scene and its physically based rendering through a pinhole camera.

The scene is the paper's workspace: a table (the plane Y = 0), a wall behind it (the plane
Z = ``wall_z_m``), the target object and, in cluttered scenes, other objects, all solid
primitives (:mod:`cvs_embedded.sim.geometry`). The camera is a pinhole with the intrinsics of
:class:`Intrinsics` (OpenCV convention: x right, y down, z along the optical axis, pixel centres at
integer coordinates), placed by a :class:`Pose`.

:func:`render` casts one ray per sub-sample (``ss`` x ``ss`` per pixel, then averaged, as a sensor
integrates light over its pixels), finds the nearest surface, and shades it with a Lambertian
term and a Blinn-Phong highlight under a ceiling lamp (an area light, so shadows are soft) plus
sky-like ambient light. The red laser spot is light added where the laser's beam meets the first
surface on its path, seen only where the camera sees that surface. The output is linear radiance
(relative units, a white surface under the lamp is about 1); :mod:`cvs_embedded.sim.sensor` turns it
into an 8-bit BGR frame.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .geometry import Material, Primitive, cast, rot_x, rot_y, rot_z
from .textures import Texture

__all__ = ["Intrinsics", "Pose", "Surface", "Lighting", "Laser", "Scene", "RenderResult", "render"]

TABLE = 0
WALL = 1


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics in pixels; the defaults are the project's 640x480 camera."""

    width: int = 640
    height: int = 480
    fx: float = 554.3
    fy: float = 554.3
    cx: float = 319.5
    cy: float = 239.5

    def __post_init__(self) -> None:
        for name in ("width", "height"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not 8 <= v <= 8192:
                raise ValueError(f"Intrinsics.{name} must be an integer in [8, 8192], got {v!r}")
        for name in ("fx", "fy", "cx", "cy"):
            v = getattr(self, name)
            if not isinstance(v, (int, float, np.floating)) or not np.isfinite(v):
                raise ValueError(f"Intrinsics.{name} must be a finite number, got {v!r}")
        if self.fx <= 0 or self.fy <= 0:
            raise ValueError(f"Intrinsics focal lengths must be positive, got fx={self.fx}, fy={self.fy}")

    def project(self, p_cam: np.ndarray) -> tuple[float, float]:
        """Pixel of a camera-frame point (z > 0)."""
        return (self.fx * p_cam[0] / p_cam[2] + self.cx, self.fy * p_cam[1] / p_cam[2] + self.cy)


# camera axes (x right, y down, z forward) -> world axes (X right, Y up, Z forward)
_CAM_TO_WORLD_LEVEL = np.diag([1.0, -1.0, 1.0])


@dataclass(frozen=True)
class Pose:
    """Camera pose: ``position`` in the world [m] and ``R`` mapping camera to world directions."""

    position: np.ndarray
    R: np.ndarray

    @staticmethod
    def level(height_m: float, x_m: float = 0.0, z_m: float = 0.0, yaw_rad: float = 0.0,
              pitch_rad: float = 0.0, roll_rad: float = 0.0) -> "Pose":
        """A camera ``height_m`` above the table looking along +Z; positive yaw turns right,
        positive pitch looks down, roll turns about the optical axis."""
        R = rot_y(yaw_rad) @ rot_x(pitch_rad) @ _CAM_TO_WORLD_LEVEL @ rot_z(roll_rad)
        return Pose(np.array([x_m, height_m, z_m], dtype=np.float64), R)

    def to_camera(self, p_world: np.ndarray) -> np.ndarray:
        return self.R.T @ (np.asarray(p_world, dtype=np.float64) - self.position)

    def to_world(self, p_cam: np.ndarray) -> np.ndarray:
        return self.R @ np.asarray(p_cam, dtype=np.float64) + self.position

    def direction_to_world(self, d_cam: np.ndarray) -> np.ndarray:
        return self.R @ np.asarray(d_cam, dtype=np.float64)


@dataclass(frozen=True)
class Surface:
    """A plane's optics: a uniform albedo or a texture, and a broad sheen."""

    bgr: tuple[float, float, float] = (0.6, 0.6, 0.6)
    texture: Texture | None = None
    specular: float = 0.03
    shininess: float = 12.0
    sonar: float = 0.9
    sonar_rough: float = 0.02


@dataclass(frozen=True)
class Lighting:
    """A ceiling lamp (a square area light facing down) and ambient light, in relative units."""

    key_position: tuple[float, float, float] = (0.25, 1.30, 0.15)
    key_size_m: float = 0.35
    key_bgr: tuple[float, float, float] = (0.92, 1.0, 1.06)   # warm white
    key_irradiance: float = 1.0
    ambient_bgr: tuple[float, float, float] = (1.0, 1.0, 0.96)
    ambient: float = 0.35

    def scaled(self, factor: float) -> "Lighting":
        return Lighting(self.key_position, self.key_size_m, self.key_bgr, self.key_irradiance * factor,
                        self.ambient_bgr, self.ambient * factor)


@dataclass(frozen=True)
class Laser:
    """The laser pointer, fixed to the camera housing.

    ``origin_cam`` is its exit pupil in camera coordinates [m] and ``direction_cam`` its beam
    direction (unit) in camera coordinates. ``sigma_m`` is the Gaussian radius of the spot on a
    surface (growing by ``divergence_rad`` per metre of throw) and ``peak`` the spot's peak
    irradiance relative to the lamp (a saturating spot is several times full scale). ``response_bgr``
    is what the sensor's B, G, R channels see of 650 nm light.
    """

    origin_cam: tuple[float, float, float] = (0.0, -0.025, 0.0)
    direction_cam: tuple[float, float, float] = (0.0, 0.0, 1.0)
    sigma_m: float = 0.0008
    divergence_rad: float = 0.0008
    peak: float = 14.0
    response_bgr: tuple[float, float, float] = (0.03, 0.09, 1.0)


@dataclass
class Scene:
    """Everything in front of the camera. ``prims`` carry ``obj_id`` >= 2; ``target_id`` is the
    object the laser is aimed at."""

    prims: list[Primitive]
    table: Surface = field(default_factory=Surface)
    wall: Surface = field(default_factory=lambda: Surface(bgr=(0.62, 0.66, 0.68)))
    wall_z_m: float = 0.85
    lighting: Lighting = field(default_factory=Lighting)
    target_id: int = 2
    laser: Laser | None = field(default_factory=Laser)

    def object_prims(self, obj_id: int) -> list[Primitive]:
        return [p for p in self.prims if p.obj_id == obj_id]


@dataclass
class RenderResult:
    radiance: np.ndarray          # (H, W, 3) float32 linear BGR
    coverage: np.ndarray          # (H, W) float32 fraction of each pixel covered by the target
    obj_id: np.ndarray            # (H, W) int16 object seen at the pixel centre (0 table, 1 wall)
    depth: np.ndarray             # (H, W) float32 camera z [m] at the pixel centre
    target_min_depth_m: float     # the nearest camera z of the target's visible surface (inf if unseen)
    laser_world: np.ndarray | None   # where the beam meets the first surface
    laser_px: tuple[float, float] | None  # its pixel, None if out of view or hidden from the camera
    laser_obj: int                # the object the beam hits (-1 none)


def _plane_hits(o, d, wall_z: float):
    with np.errstate(divide="ignore", invalid="ignore"):
        t_table = np.where(d[1] < -1e-9, (0.0 - o[1]) / d[1], np.inf)
        t_wall = np.where(d[2] > 1e-9, (wall_z - o[2]) / d[2], np.inf)
    t_table = np.where(t_table > 1e-6, t_table, np.inf)
    t_wall = np.where(t_wall > 1e-6, t_wall, np.inf)
    return t_table, t_wall


def trace(scene: Scene, o, d, candidates=None):
    """Nearest surface along rays: (t, surface id, Hits of the primitives).

    Surface ids: 0 table, 1 wall, 2 + k primitive ``k``.
    """
    t_table, t_wall = _plane_hits(o, d, scene.wall_z_m)
    hits = cast(scene.prims, o, d, candidates=candidates)
    t = np.minimum(t_table, t_wall).astype(np.float32)
    sid = np.where(t_table <= t_wall, TABLE, WALL).astype(np.int16)
    sid = np.where(np.isfinite(t), sid, -1).astype(np.int16)
    use = hits.t < t
    sid = np.where(use, hits.prim.astype(np.int16) + 2, sid)
    t = np.where(use, hits.t, t)
    return t, sid, hits


def _rays_from_pixels(K: Intrinsics, pose: Pose, pu: np.ndarray, pv: np.ndarray):
    """World directions (unit) of the rays through sub-pixel positions ``pu, pv``, and the
    camera-z component of each (to turn hit distances into depths)."""
    X = ((pu - K.cx) / K.fx).astype(np.float32)
    Y = ((pv - K.cy) / K.fy).astype(np.float32)
    inv = 1.0 / np.sqrt(X * X + Y * Y + 1.0)
    cx, cy, cz = X * inv, Y * inv, inv
    R = [[float(v) for v in row] for row in pose.R]
    d = [(R[i][0] * cx + R[i][1] * cy + R[i][2] * cz) for i in range(3)]
    return d, cz


@dataclass
class _LaserBeam:
    origin: np.ndarray
    direction: np.ndarray
    t_hit: float
    params: Laser


def _shade(scene: Scene, pose: Pose, K: Intrinsics, pu: np.ndarray, pv: np.ndarray, rng: np.random.Generator,
           beam: _LaserBeam | None, n_light: int = 1, grid_shape: tuple[int, int] | None = None):
    """Trace and shade rays through sub-pixel positions ``pu, pv`` (flat arrays).

    Returns (radiance (N, 3), surface id, face, object id, camera depth, albedo). ``grid_shape``
    (rows, cols) tells that the batch is the full pixel grid, which allows a cheaper cull.
    """
    d, cam_z = _rays_from_pixels(K, pose, pu, pv)
    o = tuple(float(v) for v in pose.position)
    n_rays = d[0].size
    rects = [_screen_rect(_cube(p), pose, K) for p in scene.prims]
    cam_cand = [_cands(r, pu, pv, grid_shape) for r in rects]
    t, sid, hits = trace(scene, o, d, cam_cand)
    face = np.where(sid >= 2, hits.face, 0).astype(np.int8)

    P = [np.where(np.isfinite(t), o[i] + t * d[i], 0.0).astype(np.float32) for i in range(3)]
    N = [np.zeros(n_rays, np.float32) for _ in range(3)]
    alb = np.zeros((n_rays, 3), np.float32)
    ks = np.zeros(n_rays, np.float32)
    shin = np.ones(n_rays, np.float32)
    for surf_id, surf, normal, uv in ((TABLE, scene.table, (0.0, 1.0, 0.0), (0, 2)),
                                      (WALL, scene.wall, (0.0, 0.0, -1.0), (0, 1))):
        m = np.flatnonzero(sid == surf_id)
        if m.size == 0:
            continue
        for i in range(3):
            N[i][m] = normal[i]
        alb[m] = surf.texture.sample(P[uv[0]][m], P[uv[1]][m]) if surf.texture is not None else surf.bgr
        ks[m] = surf.specular
        shin[m] = surf.shininess
    for k, p in enumerate(scene.prims):
        m = np.flatnonzero(sid == k + 2)
        if m.size == 0:
            continue
        for i in range(3):
            N[i][m] = hits.n[i][m]
        mat: Material = p.material
        col = np.broadcast_to(np.asarray(mat.bgr, np.float32), (m.size, 3)).copy()
        for axis, lo, hi, bgr in mat.bands:
            q = hits.local[axis][m]
            col[(q >= lo) & (q < hi)] = bgr
        alb[m] = col
        ks[m] = mat.specular
        shin[m] = mat.shininess

    L = scene.lighting
    hit_any = sid >= 0
    key = np.asarray(L.key_bgr, np.float32) * np.float32(L.key_irradiance)
    diff = np.zeros(n_rays, np.float32)
    spec = np.zeros(n_rays, np.float32)
    sh_rects = [_screen_rect(_shadow_hull(p, L, scene.wall_z_m), pose, K) for p in scene.prims]
    # stratified points on the square lamp; n_light of them per ray (soft shadows)
    side = int(np.ceil(np.sqrt(n_light)))
    for j in range(n_light):
        gx, gz = (j % side + rng.random(n_rays, dtype=np.float32)) / side, (j // side + rng.random(n_rays, dtype=np.float32)) / side
        lx = np.float32(L.key_position[0]) + (gx - 0.5) * np.float32(L.key_size_m)
        lz = np.float32(L.key_position[2]) + (gz - 0.5) * np.float32(L.key_size_m)
        lv = [lx - P[0], np.float32(L.key_position[1]) - P[1], lz - P[2]]
        ldist = np.sqrt(lv[0] ** 2 + lv[1] ** 2 + lv[2] ** 2)
        ldir = [c / ldist for c in lv]
        ndl = N[0] * ldir[0] + N[1] * ldir[1] + N[2] * ldir[2]
        lit = hit_any & (ndl > 0)
        li = np.flatnonzero(lit)
        vis = np.zeros(n_rays, np.float32)
        if li.size:
            vis[li] = 1.0
            if scene.prims:
                pos_in_li = np.full(n_rays, -1, np.int64)
                pos_in_li[li] = np.arange(li.size)
                sh_cand = []
                for r in sh_rects:
                    c = _cands(r, pu, pv, grid_shape)
                    if c is None:
                        sh_cand.append(None)
                    else:
                        sh_cand.append(pos_in_li[c][lit[c]])
                so = [P[i][li] + N[i][li] * np.float32(2e-4) for i in range(3)]
                sd = [ldir[i][li] for i in range(3)]
                sh = cast(scene.prims, so, sd, tmax=ldist[li], need_surface=False, candidates=sh_cand)
                vis[li] = (sh.prim < 0).astype(np.float32)
        ndl = np.maximum(ndl, 0.0) * vis
        hx, hy, hz = ldir[0] - d[0], ldir[1] - d[1], ldir[2] - d[2]
        hn = np.sqrt(hx * hx + hy * hy + hz * hz) + np.float32(1e-12)
        ndh = np.maximum((N[0] * hx + N[1] * hy + N[2] * hz) / hn, 0.0)
        diff += ndl
        spec += ks * np.power(ndh, shin) * (ndl > 0)
    diff /= n_light
    spec /= n_light
    if grid_shape is not None and scene.prims:
        # few lamp samples per pixel are noisy in the penumbrae: smooth the lighting term over the
        # table and the wall (normalised convolution, so objects do not bleed into it)
        import cv2

        h, w = grid_shape
        plane = ((sid == TABLE) | (sid == WALL)).reshape(h, w).astype(np.float32)
        k = (0, 0)
        den = cv2.GaussianBlur(plane, k, 1.5)
        for arr in (diff, spec):
            img = arr.reshape(h, w)
            num = cv2.GaussianBlur(img * plane, k, 1.5)
            sm = np.where(den > 1e-3, num / np.maximum(den, 1e-3), img)
            arr[:] = np.where(plane > 0, sm, img).ravel()
    amb = np.float32(L.ambient) * (np.float32(0.6) + np.float32(0.4) * N[1])
    rad = alb * (diff[:, None] * key + amb[:, None] * np.asarray(L.ambient_bgr, np.float32))
    rad += spec[:, None] * key
    rad[~hit_any] = 0.0

    if beam is not None:
        las = beam.params
        lo, ldw = beam.origin, beam.direction
        sig_far = las.sigma_m + las.divergence_rad * beam.t_hit
        v = [P[i] - np.float32(lo[i]) for i in range(3)]
        s_al = v[0] * np.float32(ldw[0]) + v[1] * np.float32(ldw[1]) + v[2] * np.float32(ldw[2])
        perp2 = v[0] ** 2 + v[1] ** 2 + v[2] ** 2 - s_al**2
        cand = np.flatnonzero(hit_any & (s_al > 0) & (perp2 < (5 * sig_far) ** 2))
        if cand.size:
            vc = [v[i][cand] for i in range(3)]
            dist = np.sqrt(vc[0] ** 2 + vc[1] ** 2 + vc[2] ** 2)
            dirc = [vc[i] / dist for i in range(3)]
            tt, _, _ = trace(scene, tuple(float(x) for x in lo), dirc)
            unshadowed = tt >= dist - 5e-4
            sig = las.sigma_m + las.divergence_rad * s_al[cand]
            cosi = np.maximum(-(N[0][cand] * ldw[0] + N[1][cand] * ldw[1] + N[2][cand] * ldw[2]), 0.0)
            e = las.peak * np.exp(-perp2[cand] / (2 * sig**2)) * cosi * unshadowed
            # the beam's red light reflected by the surface's red albedo (plus a little gloss)
            red_reflect = alb[cand, 2] + ks[cand]
            rad[cand] += (e * red_reflect)[:, None].astype(np.float32) * np.asarray(las.response_bgr, np.float32)
    obj = _sid_to_obj(scene, sid)
    depth = np.where(np.isfinite(t), t * cam_z, np.inf).astype(np.float32)
    return rad, sid, face, obj, depth, alb


def _neighbour_differs(a: np.ndarray) -> np.ndarray:
    """True where any of the 8 neighbours of a 2-D array differs from the pixel."""
    p = np.pad(a, 1, mode="edge")
    h, w = a.shape
    out = np.zeros(a.shape, bool)
    for dy in (0, 1, 2):
        for dx in (0, 1, 2):
            if dy == 1 and dx == 1:
                continue
            out |= p[dy:dy + h, dx:dx + w] != a
    return out


def render(scene: Scene, pose: Pose, K: Intrinsics = Intrinsics(), *, ss: int = 3,
           rng: np.random.Generator | None = None, adaptive: bool = True) -> RenderResult:
    """Render ``scene`` from ``pose`` as linear radiance, anti-aliased with ``ss`` x ``ss``
    sub-samples per pixel.

    With ``adaptive`` (default) every pixel is first traced through its centre; pixels where the
    visible surface, face or albedo changes within the 3 x 3 neighbourhood (object outlines, label
    and texture edges) and the pixels of the laser spot are then traced again with ``ss`` x ``ss``
    stratified sub-samples and averaged, which is what full supersampling gives at a fraction of
    the cost. ``adaptive=False`` supersamples every pixel.
    """
    if isinstance(ss, bool) or not isinstance(ss, (int, np.integer)) or not 1 <= ss <= 6:
        raise ValueError(f"ss (supersampling factor) must be an integer in [1, 6], got {ss!r}")
    rng = rng if rng is not None else np.random.default_rng(0)
    H, W = K.height, K.width
    beam = None
    laser_world = None
    laser_px = None
    laser_obj = -1
    o = tuple(float(v) for v in pose.position)
    if scene.laser is not None:
        las = scene.laser
        lo = pose.to_world(np.asarray(las.origin_cam))
        ldw = pose.direction_to_world(np.asarray(las.direction_cam) / np.linalg.norm(las.direction_cam))
        t1, s1, _ = trace(scene, tuple(float(v) for v in lo), [np.array([ldw[i]]) for i in range(3)])
        if np.isfinite(t1[0]):
            beam = _LaserBeam(lo, ldw, float(t1[0]), las)
            laser_world = lo + float(t1[0]) * ldw
            laser_obj = _obj_of(scene, int(s1[0]))
            pc = pose.to_camera(laser_world)
            if pc[2] > 1e-3:
                u, vv = K.project(pc)
                if -0.5 <= u < W - 0.5 and -0.5 <= vv < H - 0.5:
                    dcam = pose.direction_to_world(pc / np.linalg.norm(pc))
                    tc, _, _ = trace(scene, o, [np.array([dcam[i]]) for i in range(3)])
                    if tc[0] >= np.linalg.norm(pc) - 1e-3:
                        laser_px = (float(u), float(vv))

    if adaptive and ss > 1:
        vv_, uu_ = np.mgrid[0:H, 0:W]
        pu = uu_.ravel().astype(np.float32)
        pv = vv_.ravel().astype(np.float32)
        rad, sid, face, obj, depth, alb = _shade(scene, pose, K, pu, pv, rng, beam, n_light=3, grid_shape=(H, W))
        key = (sid.astype(np.int32) * 16 + face).reshape(H, W)
        edge = _neighbour_differs(key)
        a = alb.reshape(H, W, 3)
        ap = np.pad(a, ((1, 1), (1, 1), (0, 0)), mode="edge")
        on_prim = (sid >= 2).reshape(H, W)
        for dy, dx in ((0, 1), (2, 1), (1, 0), (1, 2)):
            # label bands on objects (plane textures are band-limited to about a pixel already)
            edge |= (np.abs(ap[dy:dy + H, dx:dx + W] - a).max(axis=2) > 0.06) & on_prim
        if laser_world is not None:
            pc = pose.to_camera(laser_world)
            if pc[2] > 1e-3:
                u, v_ = K.project(pc)
                rr = 6.0 * K.fx * (beam.params.sigma_m + beam.params.divergence_rad * beam.t_hit) / pc[2] + 2
                edge[max(0, int(v_ - rr)):int(v_ + rr) + 1, max(0, int(u - rr)):int(u + rr) + 1] = True
        rad_img = rad.reshape(H, W, 3)
        obj_img = obj.reshape(H, W)
        depth_img = depth.reshape(H, W)
        coverage = (obj_img == scene.target_id).astype(np.float32)
        ey, ex = np.nonzero(edge)
        if ey.size:
            offs = (np.arange(ss, dtype=np.float32) + 0.5) / ss - 0.5
            oy, ox = np.meshgrid(offs, offs, indexing="ij")
            su = (ex[:, None] + ox.ravel()[None, :]).ravel().astype(np.float32)
            sv = (ey[:, None] + oy.ravel()[None, :]).ravel().astype(np.float32)
            r2, _, _, o2, d2, _ = _shade(scene, pose, K, su, sv, rng, beam, n_light=1)
            n = ss * ss
            rad_img[ey, ex] = r2.reshape(-1, n, 3).mean(axis=1)
            coverage[ey, ex] = (o2.reshape(-1, n) == scene.target_id).mean(axis=1)
            is_t2 = o2 == scene.target_id
            tmin2 = float(d2[is_t2].min()) if np.any(is_t2) else float("inf")
        else:
            tmin2 = float("inf")
        is_t = obj == scene.target_id
        tmin = min(float(depth[is_t].min()) if np.any(is_t) else float("inf"), tmin2)
        return RenderResult(rad_img.astype(np.float32), coverage, obj_img.astype(np.int16), depth_img, tmin,
                            laser_world, laser_px, laser_obj)

    offs = (np.arange(ss, dtype=np.float32) + 0.5) / ss - 0.5
    rows = (np.arange(H, dtype=np.float32)[:, None] + offs[None, :]).ravel()
    cols = (np.arange(W, dtype=np.float32)[:, None] + offs[None, :]).ravel()
    PV, PU = np.meshgrid(rows, cols, indexing="ij")
    rad, sid, face, obj, depth, _ = _shade(scene, pose, K, PU.ravel(), PV.ravel(), rng, beam, n_light=1,
                                           grid_shape=(H * ss, W * ss) if ss == 1 else None)
    rad_img = rad.reshape(H, ss, W, ss, 3).mean(axis=(1, 3)).astype(np.float32)
    is_t = obj == scene.target_id
    coverage = is_t.reshape(H, ss, W, ss).mean(axis=(1, 3)).astype(np.float32)
    c = ss // 2
    obj_c = obj.reshape(H, ss, W, ss)[:, c, :, c]
    depth_c = depth.reshape(H, ss, W, ss)[:, c, :, c]
    tmin = float(depth[is_t].min()) if np.any(is_t) else float("inf")
    return RenderResult(rad_img, coverage, obj_c.astype(np.int16), depth_c, tmin, laser_world, laser_px, laser_obj)


def _cube(p: Primitive) -> np.ndarray:
    """The 8 corners of the cube around a primitive's bounding sphere."""
    c, r = p.bound()
    r = r * 1.01 + 1e-4
    g = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=np.float64)
    return c + r * g


def _shadow_hull(p: Primitive, L: Lighting, wall_z: float) -> np.ndarray:
    """Points whose convex hull holds the primitive and the shadow it can cast on table or wall."""
    q = _cube(p)
    h = L.key_size_m / 2
    lights = np.array([[L.key_position[0] + sx * h, L.key_position[1], L.key_position[2] + sz * h]
                       for sx in (-1, 1) for sz in (-1, 1)])
    pts = [q]
    for lc in lights:
        v = q - lc
        with np.errstate(divide="ignore", invalid="ignore"):
            s_t = np.where(v[:, 1] < -1e-9, (0.0 - lc[1]) / v[:, 1], np.inf)
            s_w = np.where(v[:, 2] > 1e-9, (wall_z - lc[2]) / v[:, 2], np.inf)
        s_hit = np.minimum(s_t, s_w)
        ok = np.isfinite(s_hit)
        if not np.all(ok):
            return np.array([[0.0, 0.0, -1.0]])  # shadow can go anywhere: no cull (point behind camera)
        pts.append(lc + s_hit[:, None] * v)
    return np.concatenate(pts)


def _screen_rect(points: np.ndarray, pose: Pose, K: Intrinsics):
    """Pixel rectangle (u0, u1, v0, v1) that bounds the projection of ``points``; None when a
    point is behind the camera (then nothing can be culled)."""
    pc = (points - pose.position) @ pose.R   # rows: camera coordinates
    if np.any(pc[:, 2] <= 1e-3):
        return None
    u = K.fx * pc[:, 0] / pc[:, 2] + K.cx
    v = K.fy * pc[:, 1] / pc[:, 2] + K.cy
    return (float(u.min()) - 1.0, float(u.max()) + 1.0, float(v.min()) - 1.0, float(v.max()) + 1.0)


def _cands(rect, pu: np.ndarray, pv: np.ndarray, grid_shape) -> np.ndarray | None:
    """Indices of the rays whose pixel lies in ``rect`` (None = all rays)."""
    if rect is None:
        return None
    u0, u1, v0, v1 = rect
    if grid_shape is not None:
        h, w = grid_shape
        c0, c1 = max(int(np.floor(u0)), 0), min(int(np.ceil(u1)), w - 1)
        r0, r1 = max(int(np.floor(v0)), 0), min(int(np.ceil(v1)), h - 1)
        if c0 > c1 or r0 > r1:
            return np.empty(0, dtype=np.int64)
        rows = np.arange(r0, r1 + 1, dtype=np.int64)
        cols = np.arange(c0, c1 + 1, dtype=np.int64)
        return (rows[:, None] * w + cols[None, :]).ravel()
    return np.flatnonzero((pu >= u0) & (pu <= u1) & (pv >= v0) & (pv <= v1))


def _obj_table(scene: Scene) -> np.ndarray:
    return np.array([TABLE, WALL] + [p.obj_id for p in scene.prims], dtype=np.int16)


def _sid_to_obj(scene: Scene, sid: np.ndarray) -> np.ndarray:
    tab = _obj_table(scene)
    return np.where(sid >= 0, tab[np.maximum(sid, 0)], -1).astype(np.int16)


def _obj_of(scene: Scene, sid: int) -> int:
    if sid < 0:
        return -1
    return int(_obj_table(scene)[sid])
