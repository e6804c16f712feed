"""A simple synthetic scene for closed-loop runs: the paper's 18 target objects (Table 2) rendered
as shaded silhouettes (``cvs_embedded.synth``) at a reaching distance, seen while a virtual user
aims, and an SRF04-like ultrasound reading with the paper's error modes.

The camera and the ranger are driven by a clock (the controller's EMG time), so a frame or a ping
always belongs to the moment the controller asks for it. Frames are rendered ahead for each trial
(a few aiming poses), then served by time: while the user is still moving onto the target the
frames show it off-centre; once on target they jitter slightly.
"""
from __future__ import annotations

import csv
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from .base import DistanceSource, Frame, FrameSource, Ping, US_PER_CM

__all__ = ["TargetObject", "table2_objects", "SyntheticScene", "Sim3dScene", "SceneCamera", "SceneUltrasound"]


@dataclass(frozen=True)
class TargetObject:
    name: str
    grasp: str          # the paper's expected grasp (Table 2)
    short_m: float
    long_m: float
    mass_g: float
    shape: str = "rect"
    angle_deg: float = 0.0


# Silhouette shape and orientation as seen by the camera when the user aims palm down.
_SHAPES = {
    "Cylinder": ("cylinder", 90.0), "Big cup": ("cylinder", 90.0), "Big bottle": ("cylinder", 90.0),
    "Spray can": ("cylinder", 90.0), "Small bottle": ("cylinder", 90.0), "Very small bottle": ("cylinder", 90.0),
    "Tennis ball": ("ellipse", 0.0), "Rubber 1": ("rect", 0.0), "Rubber 2": ("rect", 0.0),
    "Lego element": ("rect", 0.0), "Light bulb box": ("rect", 90.0), "Felt-tip pen 1": ("cylinder", 0.0),
    "Pen": ("cylinder", 0.0), "Felt-tip pen 2": ("cylinder", 0.0), "Pen box 1": ("rect", 0.0),
    "Pen box 2": ("rect", 0.0), "Plastic box": ("rect", 0.0),
}

_TABLE2 = """grasp,object,short_axis_cm,long_axis_cm,mass_g
PL,Cylinder,10,18,650
PL,Cylinder,11,17,600
PM,Big cup,8,9,280
PM,Big bottle,8,25,550
PS,Spray can,6,12,220
PS,Small bottle,6,22,480
B,Rubber 1,1,1.5,10
B,Rubber 2,1.5,3,15
TS,Lego element,3,5.5,10
TS,Very small bottle,3,7,30
TM,Tennis ball,6,6,60
TM,Light bulb box,5,5,70
LS,Felt-tip pen 1,1,11.5,20
LS,Pen,1,13,25
LM,Felt-tip pen 2,2.5,11.5,30
LM,Pen box 1,2.5,16,40
LL,Pen box 2,4,16,35
LL,Plastic box,3.5,13,80
"""


def table2_objects() -> list[TargetObject]:
    """The 18 objects of the paper's Table 2 (grasp, silhouette S x L, mass)."""
    out = []
    for i, r in enumerate(csv.DictReader(_TABLE2.splitlines())):
        shape, ang = _SHAPES.get(r["object"], ("rect", 0.0))
        name = r["object"] if r["object"] != "Cylinder" else f"Cylinder {1 + (i == 1)}"
        out.append(TargetObject(name, r["grasp"], float(r["short_axis_cm"]) / 100, float(r["long_axis_cm"]) / 100,
                                float(r["mass_g"]), shape, ang))
    return out




_COLOURS = [(40, 90, 200), (60, 160, 60), (170, 70, 40), (30, 30, 160), (120, 60, 140), (20, 140, 180)]


class SyntheticScene:
    """The world of one trial: which object, where, how well the user aims, and when."""

    def __init__(self, camera, *, seed: int = 0, poses: int = 5, supersample: int = 2):
        self.camera = camera
        self._rng = np.random.default_rng(seed)
        self._poses = poses
        self._ss = supersample
        self.target: Optional[TargetObject] = None
        self.distance_m = 0.4
        self._frames: list[np.ndarray] = []
        self._approach: list[np.ndarray] = []
        self._aim_start = 0.0
        self._on_target_at = 0.0
        self.sonar_miss = False

    def set_trial(self, obj: TargetObject, distance_m: float, aim_start_s: float, on_target_s: float,
                  aim_good: bool = True, sonar_miss_p: float = 0.05) -> None:
        """Render the trial's frames: two approach poses (target off-centre) and ``poses`` on target
        (small jitter; a bad aim leaves the laser off the object's centre)."""
        from ..synth import SyntheticObject, render

        self.target, self.distance_m = obj, distance_m
        self._aim_start, self._on_target_at = aim_start_s, on_target_s
        rng = self._rng
        colour = _COLOURS[int(rng.integers(len(_COLOURS)))]
        w, h = self.camera.width, self.camera.height

        def frame(offset, jitter_deg, seed, laser_off=(0.0, 0.0)):
            o = SyntheticObject(obj.short_m, obj.long_m, obj.shape, obj.angle_deg + jitter_deg, colour, offset)
            return render(o, distance_m, self.camera, laser_offset_px=laser_off, supersample=self._ss, seed=seed)

        self._approach = [frame((0.35 * w * s, 0.25 * h), 0.0, int(rng.integers(1 << 30)),
                                laser_off=(-0.35 * w * s, -0.25 * h)) for s in (1, -1)]
        self._frames = []
        for _ in range(self._poses):
            off = tuple(rng.normal(0.0, 0.02 * min(w, h), 2))
            laser = (0.0, 0.0)
            if not aim_good:  # the laser lands beside the object
                f_px = self.camera.fx * max(obj.short_m, obj.long_m) / distance_m
                laser = (float(rng.choice([-1, 1]) * (0.7 * f_px + 0.08 * w)), 0.0)
            self._frames.append(frame(off, float(rng.normal(0.0, 5.0)), int(rng.integers(1 << 30)), laser))
        miss_p = sonar_miss_p * (3.0 if obj.short_m < 0.02 else 1.0)  # small objects: the beam misses
        self.sonar_miss = bool(rng.random() < miss_p)

    def frame_at(self, t_s: float) -> Optional[np.ndarray]:
        if self.target is None:
            return None
        if t_s < self._on_target_at:
            return self._approach[int((t_s - self._aim_start) * 4) % 2]
        return self._frames[int((t_s - self._on_target_at) * 7) % len(self._frames)]

    def echo_at(self, t_s: float) -> Optional[float]:
        """SRF04 echo pulse width [s]: range noise of ~1 cm; when the beam misses a small target it
        reports the table/wall behind it (the paper's distance errors)."""
        if self.target is None:
            return None
        d = self.distance_m + (0.15 if self.sonar_miss else 0.0) + float(self._rng.normal(0.0, 0.01))
        d = max(d, 0.03)
        return d * 100.0 * US_PER_CM * 1e-6


class SceneCamera(FrameSource):
    def __init__(self, scene: SyntheticScene, clock: Callable[[], float]):
        self.scene, self._clock = scene, clock

    def read(self) -> Optional[Frame]:
        t = self._clock()
        img = self.scene.frame_at(t)
        return None if img is None else Frame(t, img)


class SceneUltrasound(DistanceSource):
    def __init__(self, scene: SyntheticScene, clock: Callable[[], float]):
        self.scene, self._clock = scene, clock

    def read(self) -> Ping:
        from .base import echo_to_distance_m

        t = self._clock()
        echo = self.scene.echo_at(t)
        return Ping(t, echo_to_distance_m(echo), echo)


def _lower_priority() -> None:
    import os

    try:
        os.nice(10)
    except OSError:  # pragma: no cover - not permitted: run at normal priority
        pass


def _render_sim3d(key: tuple, distance_m: float, aim_good: bool, seed: int, cam: tuple, poses: int, ss: int,
                  condition: str) -> tuple[list[np.ndarray], list[Optional[float]]]:
    """Render one trial's frames and SRF04 readings (module level: runs in a worker process)."""
    from dataclasses import replace as _replace

    from ..sim import Intrinsics, Motion, simulate_trial
    from ..sim import table2_objects as sim_objects

    spec = {(o.grasp, round(o.short_m, 4), round(o.long_m, 4)): o for o in sim_objects()}[key]
    motion = Motion() if aim_good else _replace(Motion(), laser_aim_deg=3.5)
    tr = simulate_trial(spec, distance_m, condition, seed=seed, n_frames=poses, intrinsics=Intrinsics(*cam),
                        motion=motion, ss=ss)
    return [f.image for f in tr.frames], [f.distance_m for f in tr.frames]


class Sim3dScene:
    """The accuracy study's 3-D scene and SRF04 model (:mod:`cvs_embedded.sim`) as a closed-loop world.

    For each trial :func:`cvs_embedded.sim.simulate_trial` renders ``poses`` frames of the target on
    the table (hand tremor, aiming error, sensor noise) with the SRF04 reading of each frame; they
    are served by time once the user is on target. While the user is still moving onto the target
    no frame is delivered (the 3-D rig only models the aimed hand). A badly aimed trial uses a
    ten times larger laser aiming error. ``prefetch()`` renders upcoming trials in a worker
    process while the current one runs.
    """

    def __init__(self, camera, *, seed: int = 0, poses: int = 3, supersample: int = 2, condition: str = "plain"):
        from ..sim import CONDITIONS

        if condition not in CONDITIONS:
            raise ValueError(f"condition must be one of {', '.join(CONDITIONS)}, got {condition!r}")
        self.camera = camera
        self.condition = condition
        self._rng = np.random.default_rng(seed)
        self._poses = poses
        self._ss = supersample
        self.target: Optional[TargetObject] = None
        self.distance_m = 0.4
        self._frames: list[np.ndarray] = []
        self._readings: list[Optional[float]] = []
        self._on_target_at = 0.0
        self._pool = None
        self._pending: list[tuple[tuple, object]] = []

    @staticmethod
    def _key(obj: TargetObject) -> tuple:
        return (obj.grasp, round(obj.short_m, 4), round(obj.long_m, 4))

    def _cam(self) -> tuple:
        c = self.camera
        return (c.width, c.height, c.fx, c.fy, c.cx, c.cy)

    def prefetch(self, obj: TargetObject, distance_m: float, aim_good: bool = True) -> None:
        """Queue a trial for rendering in the background (consumed by the matching set_trial())."""
        if self._pool is None:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor

            # the renderer runs at a lower priority than the control loop it feeds
            self._pool = ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn"),
                                             initializer=_lower_priority)
        key = (self._key(obj), round(distance_m, 4), bool(aim_good))
        fut = self._pool.submit(_render_sim3d, key[0], distance_m, aim_good, int(self._rng.integers(1 << 30)),
                                self._cam(), self._poses, self._ss, self.condition)
        self._pending.append((key, fut))

    def close(self) -> None:
        if self._pool is not None:
            for _, f in self._pending:
                f.cancel()
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
            self._pending = []

    def set_trial(self, obj: TargetObject, distance_m: float, aim_start_s: float, on_target_s: float,
                  aim_good: bool = True, sonar_miss_p: float = 0.0) -> None:
        key = (self._key(obj), round(distance_m, 4), bool(aim_good))
        hit = next((i for i, (k, _) in enumerate(self._pending) if k == key), None)
        if hit is not None:
            _, fut = self._pending.pop(hit)
            frames, readings = fut.result()
        else:
            frames, readings = _render_sim3d(key[0], distance_m, aim_good, int(self._rng.integers(1 << 30)),
                                             self._cam(), self._poses, self._ss, self.condition)
        self.target, self.distance_m = obj, distance_m
        self._frames, self._readings = frames, readings
        self._on_target_at = on_target_s
        _ = (aim_start_s, sonar_miss_p)  # the SRF04 model decides by itself when the beam misses

    def _i(self, t_s: float) -> int:
        return int((t_s - self._on_target_at) * 7) % len(self._frames)

    def frame_at(self, t_s: float) -> Optional[np.ndarray]:
        if self.target is None or t_s < self._on_target_at:
            return None
        return self._frames[self._i(t_s)]

    def echo_at(self, t_s: float) -> Optional[float]:
        if self.target is None:
            return None
        d = self._readings[self._i(max(t_s, self._on_target_at))]
        return None if d is None else d * 100.0 * US_PER_CM * 1e-6
