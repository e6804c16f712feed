"""The vision API (DESIGN.md §6): Camera, Vision.measure, Vision.estimate."""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any, Sequence

import numpy as np

from . import _core
from .config import Config, load_config
from .grasp import Grasp, grasp_from_index, rule_table

__all__ = ["Camera", "Vision", "Measurement", "Decision"]


def _finite(name: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)):
        raise TypeError(f"{name} must be a number, got {type(v).__name__}")
    f = float(v)
    if not math.isfinite(f):
        raise ValueError(f"{name} must be finite, got {v!r}")
    return f


@dataclass(frozen=True)
class Camera:
    """Pinhole camera: image size and intrinsics in pixels (pixel centres at integer coordinates)."""

    width: int = 640
    height: int = 480
    fx: float = 554.3
    fy: float = 554.3
    cx: float = 319.5
    cy: float = 239.5

    def __post_init__(self) -> None:
        for name in ("width", "height"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
                raise TypeError(f"Camera.{name} must be an integer number of pixels, got {v!r}")
            if not 8 <= int(v) <= 16384:
                raise ValueError(f"Camera.{name} must be between 8 and 16384 pixels, got {v}")
        for name in ("fx", "fy"):
            f = _finite(f"Camera.{name}", getattr(self, name))
            if f <= 0:
                raise ValueError(f"Camera.{name} must be a positive focal length in pixels, got {f}")
        _finite("Camera.cx", self.cx)
        _finite("Camera.cy", self.cy)

    @classmethod
    def from_fov(cls, width: int, height: int, hfov_deg: float) -> "Camera":
        fx = 0.5 * width / math.tan(math.radians(hfov_deg) / 2)
        return cls(width, height, fx, fx, (width - 1) / 2, (height - 1) / 2)

    def scaled(self, width: int, height: int) -> "Camera":
        """The same camera at another resolution (intrinsics scaled)."""
        sx, sy = width / self.width, height / self.height
        return Camera(width, height, self.fx * sx, self.fy * sy,
                      (self.cx + 0.5) * sx - 0.5, (self.cy + 0.5) * sy - 0.5)

    def _core(self) -> Any:
        c = _core.CameraModel()
        c.width, c.height, c.fx, c.fy, c.cx, c.cy = self.width, self.height, self.fx, self.fy, self.cx, self.cy
        return c


@dataclass(frozen=True)
class Measurement:
    """One frame: ``found``, the short and long axes in metres and pixels, orientation and more."""

    found: bool
    short_m: float
    long_m: float
    angle_rad: float
    short_px: float
    long_px: float
    centroid_px: tuple[float, float]
    area_px: int
    seed_px: tuple[float, float]
    seed_source: str          # "laser", "aim" or "centre"
    truncated: bool           # the region touches the frame border: sizes are lower bounds
    distance_m: float
    reason: str | None        # why nothing was found, None when found
    edge_threshold: float
    depth_factor: float = 1.0  # round-object correction applied to short_m (1: none)
    distance_from_image: bool = False  # distance_m is the depth of the base on the table, not the one given

    @classmethod
    def _from_core(cls, m: Any) -> "Measurement":
        return cls(
            found=bool(m.found),
            short_m=float(m.short_m), long_m=float(m.long_m), angle_rad=float(m.angle_rad),
            short_px=float(m.short_px), long_px=float(m.long_px),
            centroid_px=(float(m.centroid_x), float(m.centroid_y)), area_px=int(m.area_px),
            seed_px=(float(m.seed_x), float(m.seed_y)), seed_source=str(m.seed_source),
            truncated=bool(m.truncated), distance_m=float(m.distance_m),
            reason=None if m.found else str(m.reason), edge_threshold=float(m.edge_threshold),
            depth_factor=float(m.depth_factor), distance_from_image=bool(m.distance_from_image),
        )

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class Decision:
    """The median over N frames and the grasp it selects (``grasp`` None: no decision)."""

    grasp: Grasp | None
    short_m: float
    long_m: float
    n_valid: int
    n_frames: int
    measurements: tuple[Measurement, ...] = field(default=(), repr=False)

    def to_dict(self) -> dict[str, Any]:
        return {
            "grasp": None if self.grasp is None else str(self.grasp),
            "short_m": self.short_m, "long_m": self.long_m,
            "n_valid": self.n_valid, "n_frames": self.n_frames,
        }


def _core_vision_config(cfg: Config) -> Any:
    v = cfg.vision
    c = _core.VisionConfig()
    for name in ("edge_threshold_min", "edge_noise_factor", "close_radius_px", "open_radius_px",
                 "min_region_px", "max_region_fraction", "seed_search_radius", "cut_object_max_fraction",
                 "extent_profile_fraction", "laser_enabled",
                 "shadow_rejection", "face_refinement", "slice_widths", "bar_tracking", "distance_consensus",
                 "part_grouping", "part_min_solidity", "shadow_min_ratio", "shadow_max_ratio", "shadow_chroma_tolerance",
                 "laser_min_red", "laser_min_excess", "laser_max_pixels", "laser_search_fraction",
                 "subpixel_extents", "round_depth_correction", "round_sag_fraction",
                 "distance_min_m", "distance_max_m", "ranger_parallax", "ranger_x_m", "ranger_y_m", "ranger_z_m",
                 "camera_height_m", "base_check_ratio"):
        setattr(c, name, getattr(v, name))
    return c


def check_frame(frame: Any, name: str = "frame_bgr") -> np.ndarray:
    """Validate a BGR frame without copying it; raise TypeError/ValueError naming ``name``."""
    if not isinstance(frame, np.ndarray):
        raise TypeError(f"{name} must be a numpy.ndarray of shape (H, W, 3) and dtype uint8, "
                        f"got {type(frame).__name__}")
    if frame.dtype != np.uint8:
        raise TypeError(f"{name} must have dtype uint8 (8-bit BGR), got {frame.dtype}")
    if frame.ndim != 3:
        raise ValueError(f"{name} must have 3 dimensions (H, W, 3), got ndim={frame.ndim} shape={frame.shape}")
    if frame.shape[2] != 3:
        raise ValueError(f"{name} must have 3 channels in BGR order, got shape {frame.shape}")
    if frame.shape[0] == 0 or frame.shape[1] == 0:
        raise ValueError(f"{name} is empty (shape {frame.shape})")
    return frame


class Vision:
    """The cognitive vision system: measure the pointed-at object and choose a grasp.

    ``Vision(cam)`` uses the packaged defaults; ``config=`` takes a path, a mapping of overrides or
    a :class:`~cvs_embedded.config.Config`; ``backend=`` picks "portable" (default) or "opencv".
    """

    def __init__(self, camera: Camera, config: Config | str | Any | None = None, backend: str | None = None):
        if not isinstance(camera, Camera):
            raise TypeError(f"camera must be a cvs_embedded.Camera, got {type(camera).__name__}")
        self.camera = camera
        self.config = load_config(config)
        self.backend = backend if backend is not None else self.config.vision.backend
        if self.backend not in ("portable", "opencv"):
            raise ValueError(f"backend must be 'portable' or 'opencv', got {self.backend!r}")
        if self.backend == "opencv" and not _core.has_opencv:
            raise ValueError("backend 'opencv' is not available: the extension was built without OpenCV")
        self._rules = rule_table(self.config)
        # On the host the run capacity is no constraint: a quarter of the pixels never runs out
        # (a textured table can take 8 runs per row and more); the firmware sizes its own.
        runs = self.config.vision.max_runs or max(_core.default_max_runs(camera.width, camera.height),
                                                  camera.width * camera.height // 4)
        self._engine = _core.Engine(camera._core(), _core_vision_config(self.config), self.backend,
                                    camera.width, camera.height, runs)

    # -- validation ----------------------------------------------------------------------------
    def _check_distance(self, d: Any, name: str = "distance_m") -> float:
        if isinstance(d, bool) or not isinstance(d, (int, float, np.floating, np.integer)):
            raise TypeError(f"{name} must be a number in metres, got {type(d).__name__}")
        v = float(d)
        lo, hi = self.config.vision.distance_min_m, self.config.vision.distance_max_m
        if math.isnan(v):
            raise ValueError(f"{name} is NaN; expected a distance in metres")
        if v <= 0:
            raise ValueError(f"{name} must be positive (metres), got {v}")
        if not lo <= v <= hi:
            raise ValueError(f"{name} = {v} m is implausible: the distance sensor reads {lo} m to {hi} m")
        return v

    def _check_frame(self, frame: Any, name: str) -> np.ndarray:
        f = check_frame(frame, name)
        h, w = f.shape[:2]
        if (w, h) != (self.camera.width, self.camera.height):
            if w > self.camera.width or h > self.camera.height:
                raise ValueError(f"{name} is {w}x{h}, larger than the workspace of "
                                 f"{self.camera.width}x{self.camera.height} set up for this camera")
            raise ValueError(f"{name} is {w}x{h} but the camera is {self.camera.width}x{self.camera.height}; "
                             f"use Camera.scaled() for another resolution")
        return f

    @staticmethod
    def _check_aim(aim: Any) -> tuple[float, float] | None:
        if aim is None:
            return None
        try:
            x, y = aim
        except (TypeError, ValueError):
            raise TypeError(f"aim must be an (x, y) pixel pair or None, got {aim!r}") from None
        return (_finite("aim x", x), _finite("aim y", y))

    # -- API -----------------------------------------------------------------------------------
    def measure(self, frame_bgr: np.ndarray, distance_m: float, aim: tuple[float, float] | None = None) -> Measurement:
        """Measure the target in one BGR frame at ``distance_m`` (the ultrasound reading)."""
        f = self._check_frame(frame_bgr, "frame_bgr")
        d = self._check_distance(distance_m)
        return Measurement._from_core(self._engine.measure(f, d, self._check_aim(aim)))

    def estimate(self, frames_bgr: Sequence[np.ndarray] | np.ndarray, distances_m: Sequence[float] | np.ndarray,
                 aim: tuple[float, float] | None = None) -> Decision:
        """Measure N frames and decide on the median of the valid ones (the paper used N = 10).

        With ``[vision] distance_consensus`` (default) a frame whose reading is not the one the
        frames agree on (an echo from behind a small target) is measured at the agreed distance:
        the nearest cluster of readings shared by at least two frames and a fifth of them. Its
        ``Measurement.distance_m`` says which distance was used."""
        if isinstance(frames_bgr, np.ndarray):
            if frames_bgr.ndim != 4:
                raise ValueError(f"frames_bgr as one array must have shape (N, H, W, 3), got {frames_bgr.shape}")
            frames = list(frames_bgr)  # views, no copy
        elif isinstance(frames_bgr, (list, tuple)):
            frames = list(frames_bgr)
        else:
            raise TypeError(f"frames_bgr must be a list of frames or an (N, H, W, 3) array, "
                            f"got {type(frames_bgr).__name__}")
        dist = np.asarray(distances_m, dtype=object) if not isinstance(distances_m, np.ndarray) else distances_m
        if dist.ndim != 1:
            raise ValueError(f"distances_m must be one-dimensional, got shape {dist.shape}")
        if len(frames) != len(dist):
            raise ValueError(f"frames_bgr has {len(frames)} frames but distances_m has {len(dist)} values; "
                             f"expected one distance per frame")
        if not frames:
            raise ValueError("frames_bgr is empty; expected at least one frame")
        if len(frames) > 256:
            raise ValueError(f"at most 256 frames per estimate, got {len(frames)}")
        checked = [self._check_frame(f, f"frames_bgr[{i}]") for i, f in enumerate(frames)]
        ds = [self._check_distance(d, f"distances_m[{i}]") for i, d in enumerate(dist)]
        d, ms = self._engine.estimate(checked, ds, self._check_aim(aim), self._rules,
                                      self.config.vision.min_valid_frames)
        return Decision(grasp=grasp_from_index(d.grasp), short_m=float(d.short_m), long_m=float(d.long_m),
                        n_valid=int(d.n_valid), n_frames=int(d.n_frames),
                        measurements=tuple(Measurement._from_core(m) for m in ms))

    def target_mask(self) -> np.ndarray | None:
        """The last measured target region as an (H, W) uint8 mask of 0/1, None when nothing was found."""
        out = np.zeros((self.camera.height, self.camera.width), dtype=np.uint8)
        return out if self._engine.target_mask(out) else None

    @property
    def workspace_bytes(self) -> int:
        """Bytes of the portable backend's arena (0 for the opencv backend)."""
        return int(self._engine.workspace_bytes)
