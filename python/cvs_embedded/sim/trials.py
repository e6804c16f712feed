"""Trials of the paper's protocol: a target placed on the table, the hand aimed at it, ten frames.

:func:`build_scene` lays out the workspace for one of the four conditions; :func:`simulate_trial`
places the hand, steers the laser onto the target, and produces the ten frames with hand tremor
between them (and motion blur within them), the ultrasound reading of each frame and its ground
truth.

The rig (stated here because it shapes every image): the camera is mounted on the back of the
hand, palm down, its optical axis parallel to the table at ``camera_height_m`` = 8 cm above it; the
laser pointer sits 2.5 cm above the lens and is steered by the user onto the middle of the target's
visible face (aiming error ``laser_aim_deg``), then rides rigidly with the hand; the SRF04 sits 3 cm
to the right of the lens, its axis parallel to the optical axis.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .geometry import rot_x, rot_y
from .objects import ObjectSpec, all_objects, build_object, footprint_radius
from .scene import Intrinsics, Laser, Lighting, Pose, Scene, Surface, render
from .sensor import SensorParams, capture
from .textures import make_texture
from .ultrasound import SRF04

__all__ = ["CONDITIONS", "Rig", "Motion", "FrameTruth", "Frame", "Trial", "build_scene", "simulate_trial",
           "silhouette_axes"]

CONDITIONS = ("plain", "textured", "clutter", "dim")
TARGET_ID = 2


@dataclass(frozen=True)
class Rig:
    camera_height_m: float = 0.08
    laser_offset_cam: tuple[float, float, float] = (0.0, -0.025, 0.0)
    wall_z_m: float = 0.85


@dataclass(frozen=True)
class Motion:
    """How the hand and the objects vary (standard deviations)."""

    place_m: float = 0.004            # object placement around the marked spot (x and z)
    object_yaw_deg: float = 4.0       # object rotation about the vertical
    height_m: float = 0.006           # hand height around camera_height_m
    point_yaw_deg: float = 1.5        # where the hand points
    pitch_deg: float = 1.0            # palm not quite level
    roll_deg: float = 1.5
    laser_aim_deg: float = 0.35       # the user's aim of the laser at the target
    drift_deg: float = 0.08           # random walk of the aim from frame to frame
    tremor_deg: float = 0.10          # i.i.d. tremor per frame (rotation)
    tremor_m: float = 0.0007          # i.i.d. tremor per frame (translation)
    tremor_hz: float = 9.0            # physiological tremor: sets the angular velocity (motion blur)


@dataclass(frozen=True)
class FrameTruth:
    short_m: float                 # the object's nominal camera-facing silhouette (Table 2)
    long_m: float
    silhouette_short_m: float      # the silhouette in this image, through the pinhole at distance_m
    silhouette_long_m: float
    distance_m: float              # camera z of the target's nearest visible point
    laser_px: tuple[float, float] | None
    laser_on_target: bool
    truncated: bool                # the target touches the frame border
    sonar_obj: int                 # object that produced the ultrasound echo (-1 none / ideal)


@dataclass
class Frame:
    image: np.ndarray              # (H, W, 3) uint8 BGR
    distance_m: float | None       # the distance sensor's reading (None: no echo)
    truth: FrameTruth
    coverage: np.ndarray | None = None   # target coverage per pixel (kept with keep_masks=True)


@dataclass
class Trial:
    spec: ObjectSpec
    condition: str
    nominal_distance_m: float
    frames: list[Frame] = field(default_factory=list)
    scene: Scene | None = None

    @property
    def images(self) -> list[np.ndarray]:
        return [f.image for f in self.frames]

    def distances(self, no_echo_m: float = float("nan")) -> list[float]:
        """The readings, with ``no_echo_m`` where the sensor heard nothing."""
        return [no_echo_m if f.distance_m is None else f.distance_m for f in self.frames]


def _silhouette_height(spec: ObjectSpec) -> float:
    vertical = spec.upright or spec.shape in ("cylinder", "cup", "bottle", "spray")
    return spec.long_m if vertical else spec.short_m


def _silhouette_width(spec: ObjectSpec) -> float:
    vertical = spec.upright or spec.shape in ("cylinder", "cup", "bottle", "spray")
    return spec.short_m if vertical else spec.long_m


def _plain_surfaces(rng: np.random.Generator) -> tuple[Surface, Surface]:
    table = Surface(bgr=tuple(float(v) for v in np.array([0.50, 0.52, 0.55]) * rng.uniform(0.9, 1.1)),
                    specular=0.03, shininess=12.0, sonar=0.95, sonar_rough=0.02)
    wall = Surface(bgr=tuple(float(v) for v in np.array([0.62, 0.66, 0.68]) * rng.uniform(0.9, 1.1)),
                   specular=0.0, shininess=1.0, sonar=0.9, sonar_rough=0.05)
    return table, wall


def build_scene(spec: ObjectSpec, distance_m: float, condition: str, rng: np.random.Generator,
                rig: Rig = Rig(), motion: Motion = Motion()) -> tuple[Scene, np.ndarray]:
    """The workspace with ``spec`` on the table ``distance_m`` in front of the camera (its front
    surface). Returns the scene and the aim point (the middle of the target's visible face)."""
    if condition not in CONDITIONS:
        raise ValueError(f"condition must be one of {', '.join(CONDITIONS)}, got {condition!r}")
    if not 0.05 <= distance_m <= rig.wall_z_m - 0.1:
        raise ValueError(f"distance_m must be in [0.05, {rig.wall_z_m - 0.1:.2f}] (in front of the wall), "
                         f"got {distance_m!r}")
    x0 = float(rng.normal(0.0, motion.place_m))
    z0 = float(distance_m + rng.normal(0.0, motion.place_m))
    yaw = float(np.radians(rng.normal(0.0, motion.object_yaw_deg)))
    prims = build_object(spec, TARGET_ID, x0, z0, yaw)
    table, wall = _plain_surfaces(rng)
    lighting = Lighting()
    if condition == "textured":
        table = replace(table, texture=make_texture(str(rng.choice(["wood", "check", "marble", "print"])), rng))
        wall = replace(wall, texture=make_texture(str(rng.choice(["wallpaper", "marble", "check", "print"])), rng,
                                                  texel_m=0.002))
    elif condition == "dim":
        lighting = lighting.scaled(float(rng.uniform(0.02, 0.05)))
    elif condition == "clutter":
        others = [o for o in all_objects() if o.name != spec.name]
        placed = [(x0, z0 + spec.depth_m / 2, footprint_radius(spec))]
        n = int(rng.integers(2, 5))
        oid = TARGET_ID + 1
        w_t = _silhouette_width(spec)
        for j in range(n * 4):
            if oid - TARGET_ID > n:
                break
            o = others[int(rng.integers(len(others)))]
            w_o = _silhouette_width(o)
            if j % 2 == 0:   # beside the target, at about its distance
                side = rng.choice([-1.0, 1.0])
                x = x0 + side * (w_t / 2 + w_o / 2 + rng.uniform(0.003, 0.05))
                z = z0 + rng.uniform(-0.01, 0.04)
            else:            # behind it
                z = z0 + spec.depth_m + rng.uniform(0.04, 0.25)
                x = x0 + rng.uniform(-0.15, 0.15)
            r_o = footprint_radius(o)
            c = (x, z + o.depth_m / 2)
            if z + o.depth_m > rig.wall_z_m - 0.01:
                continue
            if any(np.hypot(c[0] - px, c[1] - pz) < r_o + pr + 0.002 for px, pz, pr in placed):
                continue
            placed.append((c[0], c[1], r_o))
            prims += build_object(o, oid, x, z, float(np.radians(rng.normal(0, 15))))
            oid += 1
    scene = Scene(prims, table=table, wall=wall, wall_z_m=rig.wall_z_m, lighting=lighting, target_id=TARGET_ID,
                  laser=None)
    aim = np.array([x0, _silhouette_height(spec) / 2, z0])
    if spec.shape == "ball":
        aim[1] = spec.short_m / 2
    return scene, aim


def silhouette_axes(coverage: np.ndarray, K: Intrinsics, distance_m: float) -> tuple[float, float]:
    """Short and long extents [m] of the covered region along its principal axes, through the
    pinhole model at ``distance_m`` (what a perfect segmentation would measure)."""
    ys, xs = np.nonzero(coverage >= 0.5)
    if xs.size < 3 or not np.isfinite(distance_m):
        return 0.0, 0.0
    x = xs.astype(np.float64)
    y = ys.astype(np.float64)
    cx, cy = x.mean(), y.mean()
    cov = np.cov(np.stack([x - cx, y - cy]))
    w, v = np.linalg.eigh(cov)
    out = []
    for k in (0, 1):
        ux, uy = v[0, k], v[1, k]
        proj = (x - cx) * ux + (y - cy) * uy
        ext_px = proj.max() - proj.min() + 1.0
        out.append(distance_m * ext_px * float(np.hypot(ux / K.fx, uy / K.fy)))
    s, l_ = sorted(out)
    return s, l_


def simulate_trial(spec: ObjectSpec, distance_m: float, condition: str = "plain", *, seed: int = 0,
                   n_frames: int = 10, intrinsics: Intrinsics = Intrinsics(), rig: Rig = Rig(),
                   motion: Motion = Motion(), sensor: SensorParams = SensorParams(),
                   ultrasound: SRF04 | None = SRF04(), ss: int = 3, keep_masks: bool = False) -> Trial:
    """One trial: ``n_frames`` frames of ``spec`` at ``distance_m`` under ``condition``.

    ``ultrasound=None`` gives the ideal distance (the true distance to the front surface along the
    optical axis) instead of the SRF04 reading.
    """
    if isinstance(n_frames, bool) or not isinstance(n_frames, (int, np.integer)) or not 1 <= n_frames <= 100:
        raise ValueError(f"n_frames must be an integer in [1, 100], got {n_frames!r}")
    rng = np.random.default_rng(seed)
    K = intrinsics
    scene, aim = build_scene(spec, distance_m, condition, rng, rig, motion)
    dg = np.radians
    base = dict(height=rig.camera_height_m + rng.normal(0, motion.height_m),
                yaw=dg(rng.normal(0, motion.point_yaw_deg)), pitch=dg(rng.normal(0, motion.pitch_deg)),
                roll=dg(rng.normal(0, motion.roll_deg)))
    base_pose = Pose.level(base["height"], 0.0, 0.0, base["yaw"], base["pitch"], base["roll"])
    # steer the laser onto the aim point, with the user's aiming error
    lo = np.asarray(rig.laser_offset_cam, dtype=np.float64)
    dcam = base_pose.to_camera(aim) - lo
    dcam /= np.linalg.norm(dcam)
    err = rot_y(dg(rng.normal(0, motion.laser_aim_deg))) @ rot_x(dg(rng.normal(0, motion.laser_aim_deg)))
    dcam = err @ dcam
    scene.laser = Laser(origin_cam=tuple(float(v) for v in lo), direction_cam=tuple(float(v) for v in dcam))
    trial = Trial(spec, condition, float(distance_m), scene=scene)
    drift = np.zeros(2)
    for _ in range(n_frames):
        drift += rng.normal(0, motion.drift_deg, 2)
        tr = rng.normal(0, motion.tremor_deg, 3)
        tt = rng.normal(0, motion.tremor_m, 3)
        pose = Pose.level(base["height"] + tt[1], tt[0], tt[2], base["yaw"] + dg(drift[0] + tr[0]),
                          base["pitch"] + dg(drift[1] + tr[1]), base["roll"] + dg(tr[2]))
        r = render(scene, pose, K, ss=ss, rng=rng)
        # tremor angular velocity (sinusoid of amplitude tremor_deg at tremor_hz, random phase)
        w = 2 * np.pi * motion.tremor_hz * dg(motion.tremor_deg) * np.cos(rng.uniform(0, 2 * np.pi, 2))
        vel = (K.fx * w[0], K.fy * w[1])
        depth = r.target_min_depth_m if np.isfinite(r.target_min_depth_m) else distance_m
        cap = capture(r.radiance, rng, sensor, target_depth_m=depth, angular_velocity_px_s=vel, focal_px=K.fx)
        if ultrasound is None:
            reading, src = (float(depth) if np.isfinite(r.target_min_depth_m) else None), TARGET_ID
        else:
            echo = ultrasound.measure(scene, pose, rng)
            reading, src = echo.distance_m, echo.obj_id
        s_m, l_m = silhouette_axes(r.coverage, K, depth)
        cov = r.coverage
        truncated = bool(cov[0].any() or cov[-1].any() or cov[:, 0].any() or cov[:, -1].any())
        truth = FrameTruth(spec.short_m, spec.long_m, s_m, l_m, float(depth), r.laser_px,
                           bool(r.laser_px is not None and r.laser_obj == TARGET_ID), truncated, int(src))
        trial.frames.append(Frame(cap.image, reading, truth, cov if keep_masks else None))
    return trial
