"""The accuracy study of the paper, in silico (``cvs-embedded evaluate``).

Protocol (Došen et al. 2010): every object of Table 2 at both distances (0.30 m and 0.50 m),
``trials`` times, each trial ten frames with their distance readings; the vision system's decision
is the median over the frames (:meth:`cvs_embedded.Vision.estimate`). A frame whose ultrasound
ranging timed out has no distance and is not measured, as on the real system.

Scores, as in the paper:

* **nine grasps** -- the grasp (type and size) is the one of Table 2;
* **functional** -- the grasp is right, or of the right type with a larger aperture (e.g. PL for a
  PM object), or a similar pad grasp (TS for a B object);
* **type only** -- palmar, lateral, 3-digit or 2-digit, whatever the size;
* **merged** -- the paper's reduced command set: small and medium merged for palmar and lateral,
  one size of 3-digit grasp.

No decision (too few valid frames) counts as wrong everywhere.
"""
from __future__ import annotations

import json
import math
import os
import sys
import time
from collections import Counter
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import numpy as np

from .objects import GRASPS, ObjectSpec, all_objects, extra_objects, table2_objects
from .sensor import SensorParams
from .trials import CONDITIONS, Rig, Trial, simulate_trial
from .ultrasound import SRF04

__all__ = ["StudyConfig", "TrialResult", "run_study", "summarise", "format_report", "write_outputs",
           "grasp_type", "is_functional", "PAPER"]

PAPER = {"nine": 84.0, "functional": 90.0, "type": 93.0, "merged": 89.0}
METRICS = ("nine", "functional", "type", "merged")
METRIC_TITLES = {"nine": "nine grasps", "functional": "functional", "type": "type only", "merged": "merged"}

_TYPE = {"PL": "palmar", "PM": "palmar", "PS": "palmar", "LL": "lateral", "LM": "lateral", "LS": "lateral",
         "TM": "3-digit", "TS": "3-digit", "B": "2-digit"}
_SIZE = {"PL": 3, "PM": 2, "PS": 1, "LL": 3, "LM": 2, "LS": 1, "TM": 2, "TS": 1, "B": 1}
_MERGED = {"PL": "PL", "PM": "PMS", "PS": "PMS", "LL": "LL", "LM": "LMS", "LS": "LMS", "TM": "T", "TS": "T",
           "B": "B"}


def grasp_type(g: str) -> str:
    return _TYPE[g]


def is_functional(truth: str, pred: str | None) -> bool:
    """The paper's 'functionally right': right grasp, right type with a larger aperture, or TS for B."""
    if pred is None:
        return False
    if pred == truth:
        return True
    if _TYPE[pred] == _TYPE[truth] and _SIZE[pred] > _SIZE[truth]:
        return True
    return truth == "B" and pred == "TS"


CALIBRATION_PLATE = ObjectSpec("Calibration plate", "PL", 0.20, 0.30, "box", 0.02, (0.6, 0.6, 0.6),
                               source="calibration")
CALIBRATION_CAN = ObjectSpec("Calibration can", "PM", 0.07, 0.12, "cylinder", 0.07, (0.6, 0.6, 0.6),
                             source="calibration", upright=True)
#: what the ranger can be calibrated on (StudyConfig.srf04_target, calibrate_srf04)
CALIBRATION_TARGETS = {"can": CALIBRATION_CAN, "plate": CALIBRATION_PLATE}


@dataclass(frozen=True)
class StudyConfig:
    trials: int = 5
    conditions: tuple[str, ...] = ("plain",)
    distances: tuple[float, ...] = (0.30, 0.50)
    objects: str = "table2"            # table2, extra or all
    ultrasound: str = "srf04"          # srf04 or ideal
    seed: int = 0
    n_frames: int = 10
    jobs: int = 1
    backend: str = "portable"
    ss: int = 3
    only: tuple[str, ...] = ()         # restrict to these object names (empty: all of ``objects``)
    jpeg_quality: int | None = None    # compress every frame as JPEG of this quality (webcam MJPEG)
    # The SRF04 reads long by its walk error: a weak echo crosses the detection threshold later in
    # its burst, so the error grows with the range and depends on what returns the echo. A lab
    # calibrates the ranger before the experiment: readings of a calibration target at known
    # distances, a straight line through them (reading = offset + scale x distance), and every
    # reading then corrected to (reading - offset) / scale. srf04_target picks the target
    # (CALIBRATION_TARGETS); srf04_offset_m None = calibrate, a number = that offset [m] with
    # srf04_scale (None = 1); 0 and None = raw readings.
    srf04_offset_m: float | None = None
    srf04_scale: float | None = None
    srf04_target: str = "can"

    def __post_init__(self) -> None:
        if isinstance(self.trials, bool) or not isinstance(self.trials, int) or self.trials < 1:
            raise ValueError(f"trials must be a positive integer, got {self.trials!r}")
        if not self.conditions:
            raise ValueError("conditions must name at least one condition")
        for c in self.conditions:
            if c not in CONDITIONS:
                raise ValueError(f"unknown condition {c!r}; expected some of: {', '.join(CONDITIONS)}")
        if not self.distances:
            raise ValueError("distances must list at least one distance")
        for d in self.distances:
            if not (isinstance(d, (int, float)) and math.isfinite(d) and 0.05 <= d <= 0.75):
                raise ValueError(f"distance {d!r} m is out of range: the workspace allows 0.05 m to 0.75 m")
        if self.objects not in ("table2", "extra", "all"):
            raise ValueError(f"objects must be 'table2', 'extra' or 'all', got {self.objects!r}")
        if self.ultrasound not in ("srf04", "ideal"):
            raise ValueError(f"ultrasound must be 'srf04' or 'ideal', got {self.ultrasound!r}")
        if not isinstance(self.n_frames, int) or not 1 <= self.n_frames <= 100:
            raise ValueError(f"n_frames must be an integer in [1, 100], got {self.n_frames!r}")
        if not isinstance(self.jobs, int) or self.jobs < 1:
            raise ValueError(f"jobs must be a positive integer, got {self.jobs!r}")
        if self.backend not in ("portable", "opencv"):
            raise ValueError(f"backend must be 'portable' or 'opencv', got {self.backend!r}")

        if self.srf04_offset_m is not None and not (isinstance(self.srf04_offset_m, (int, float))
                                                    and math.isfinite(self.srf04_offset_m)
                                                    and -0.2 <= self.srf04_offset_m <= 0.2):
            raise ValueError(f"srf04_offset_m must be None (calibrate) or a number of metres in [-0.2, 0.2], "
                             f"got {self.srf04_offset_m!r}")
        if self.srf04_scale is not None:
            if not (isinstance(self.srf04_scale, (int, float)) and math.isfinite(self.srf04_scale)
                    and 0.8 <= self.srf04_scale <= 1.25):
                raise ValueError(f"srf04_scale must be None or a number in [0.8, 1.25], got {self.srf04_scale!r}")
            if self.srf04_offset_m is None:
                raise ValueError("srf04_scale needs srf04_offset_m: give both, or neither to calibrate")
        if self.srf04_target not in CALIBRATION_TARGETS:
            raise ValueError(f"srf04_target must be one of {', '.join(CALIBRATION_TARGETS)}, "
                             f"got {self.srf04_target!r}")
        if self.jpeg_quality is not None and not 5 <= self.jpeg_quality <= 100:
            raise ValueError(f"jpeg_quality must be in [5, 100], got {self.jpeg_quality!r}")
        names = {o.name.lower() for o in all_objects()} | {o.key for o in all_objects()}
        for n in self.only:
            if n.lower() not in names and n.lower().replace(" ", "-") not in names:
                raise ValueError(f"unknown object {n!r} in only; expected names like 'Pen box 2' or 'pen-box-2'")

    def object_list(self) -> tuple[ObjectSpec, ...]:
        objs = {"table2": table2_objects, "extra": extra_objects, "all": all_objects}[self.objects]()
        if self.only:
            want = {n.lower().replace(" ", "-") for n in self.only}
            objs = tuple(o for o in objs if o.key in want)
        return objs


@dataclass
class TrialResult:
    object: str
    truth: str
    condition: str
    distance_m: float
    trial: int
    seed: int
    pred: str | None
    short_m: float
    long_m: float
    n_valid: int
    n_measured: int                 # frames with a distance reading
    nominal_short_m: float
    nominal_long_m: float
    silhouette_short_m: float       # median over frames of the image silhouette (perfect segmentation)
    silhouette_long_m: float
    true_distance_m: float          # median camera-z distance to the target's front
    reading_m: float | None         # median ultrasound reading (None: no echo at all)
    sonar_on_target: float          # fraction of frames whose echo came from the target
    laser_on_target: float          # fraction of frames with the laser spot visible on the target
    reasons: dict[str, int] = field(default_factory=dict)
    seed_sources: dict[str, int] = field(default_factory=dict)

    @property
    def correct(self) -> bool:
        return self.pred == self.truth

    @property
    def functional(self) -> bool:
        return is_functional(self.truth, self.pred)

    @property
    def type_ok(self) -> bool:
        return self.pred is not None and _TYPE[self.pred] == _TYPE[self.truth]

    @property
    def merged_ok(self) -> bool:
        return self.pred is not None and _MERGED[self.pred] == _MERGED[self.truth]

    def score(self, metric: str) -> bool:
        return {"nine": self.correct, "functional": self.functional, "type": self.type_ok,
                "merged": self.merged_ok}[metric]

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d.update(correct=self.correct, functional=self.functional, type_ok=self.type_ok, merged_ok=self.merged_ok)
        return d


# ------------------------------------------------------------------------------------------------
# running
# ------------------------------------------------------------------------------------------------
_VISION: dict = {}


def _vision(backend: str, ranger: bool = False):
    """The vision engine of the study (one per backend and distance kind, kept per process), set
    up for the simulated rig: the lens at Rig.camera_height_m above the table ([vision]
    camera_height_m: the base's row checks the distance and bounds the region). ``ranger``: the
    distances are the simulated SRF04's calibrated readings, ranges from its transducer beside the lens
    (SRF04.offset_cam; its z offset is in the plate calibration's zero), sized at the depth of
    the target's centroid at that range ([vision] ranger_parallax)."""
    key = (backend, ranger)
    if key not in _VISION:
        from .. import Camera, Vision

        vis: dict = {"camera_height_m": float(Rig().camera_height_m)}
        if ranger:
            ox, oy, _ = SRF04().offset_cam
            vis.update(ranger_parallax=True, ranger_x_m=float(ox), ranger_y_m=float(oy), ranger_z_m=0.0)
        _VISION[key] = Vision(Camera(), config={"vision": vis}, backend=backend)
    return _VISION[key]


def trial_seed(seed: int, obj_index: int, dist_index: int, condition: str, k: int) -> int:
    ci = CONDITIONS.index(condition)
    return int(np.random.SeedSequence([seed, obj_index, dist_index, ci, k]).generate_state(1)[0])


def calibrate_srf04(seed: int = 0, target: str = "can", distances: Sequence[float] = (0.25, 0.35, 0.45, 0.55),
                    trials: int = 3, n_frames: int = 10) -> tuple[float, float]:
    """The SRF04's calibration as a lab measures it: ``trials`` x ``n_frames`` readings of the
    calibration target ``target`` (CALIBRATION_TARGETS) square to the beam at each known
    distance, and the straight line through the medians per distance: reading = offset + scale x
    distance. Returns (offset [m], scale).

    The target matters because the walk error does: a flat plate returns far more than anything
    the hand grasps, so its echo crosses the threshold early and its line leaves the weaker
    echoes of cans, boxes and balls reading long by a few per cent; the default, a standing
    7 cm cylinder, returns an echo of the strength of the graspable objects."""
    if target not in CALIBRATION_TARGETS:
        raise ValueError(f"unknown calibration target {target!r}; expected one of {', '.join(CALIBRATION_TARGETS)}")
    if len(distances) < 2 or len(set(distances)) < 2:
        raise ValueError(f"the calibration needs at least two different distances, got {tuple(distances)!r}")
    spec = CALIBRATION_TARGETS[target]
    xs, ys = [], []
    for i, d in enumerate(distances):
        true, read = [], []
        for k in range(trials):
            trial = simulate_trial(spec, float(d), "plain", seed=int(seed) * 1000 + i * 10 + k, n_frames=n_frames,
                                   ultrasound=SRF04(), ss=1)
            for f in trial.frames:
                if f.distance_m is not None:
                    true.append(f.truth.distance_m)
                    read.append(f.distance_m)
        if len(read) < max(3, trials * n_frames // 2):
            raise RuntimeError(f"the simulated SRF04 heard the calibration {target} at {d} m in only "
                               f"{len(read)} of {trials * n_frames} pings")
        xs.append(float(np.median(true)))
        ys.append(float(np.median(read)))
    scale, offset = np.polyfit(xs, ys, 1)
    return float(offset), float(scale)


def calibrated(cfg: StudyConfig) -> StudyConfig:
    """``cfg`` with the SRF04 calibration measured (calibrate_srf04) when it uses the SRF04 and gives
    no offset; a given offset keeps its scale (1 when none is given)."""
    if cfg.ultrasound != "srf04":
        return cfg
    if cfg.srf04_offset_m is None:
        off, scale = calibrate_srf04(cfg.seed, cfg.srf04_target)
        return replace(cfg, srf04_offset_m=off, srf04_scale=scale)
    if cfg.srf04_scale is None:
        return replace(cfg, srf04_scale=1.0)
    return cfg


def evaluate_trial(trial: Trial, backend: str, seed: int, k: int, offset_m: float = 0.0,
                   ranger: bool = True, scale: float = 1.0) -> TrialResult:
    """Run the vision system on one simulated trial, every reading corrected by the ranger's
    calibration to (reading - ``offset_m``) / ``scale``; ``ranger``: they are SRF04 ranges, not the
    true depth of the ideal mode."""
    v = _vision(backend, ranger)
    keep = [i for i, f in enumerate(trial.frames) if f.distance_m is not None]
    readings = [(trial.frames[i].distance_m - offset_m) / scale for i in keep]
    if keep:
        dec = v.estimate([trial.frames[i].image for i in keep], [max(0.031, r) for r in readings])
        pred = None if dec.grasp is None else str(dec.grasp)
        s, l_, nv = float(dec.short_m), float(dec.long_m), int(dec.n_valid)
        reasons = Counter("found" if m.found else str(m.reason) for m in dec.measurements)
        seeds = Counter(str(m.seed_source) for m in dec.measurements)
    else:
        pred, s, l_, nv = None, float("nan"), float("nan"), 0
        reasons, seeds = Counter(), Counter()
    reasons["no_echo"] += len(trial.frames) - len(keep)
    tr = [f.truth for f in trial.frames]
    return TrialResult(
        object=trial.spec.name, truth=trial.spec.grasp, condition=trial.condition,
        distance_m=trial.nominal_distance_m, trial=k, seed=seed, pred=pred, short_m=s, long_m=l_, n_valid=nv,
        n_measured=len(keep), nominal_short_m=trial.spec.short_m, nominal_long_m=trial.spec.long_m,
        silhouette_short_m=float(np.median([t.silhouette_short_m for t in tr])),
        silhouette_long_m=float(np.median([t.silhouette_long_m for t in tr])),
        true_distance_m=float(np.median([t.distance_m for t in tr])),
        reading_m=float(np.median(readings)) if readings else None,
        sonar_on_target=float(np.mean([t.sonar_obj == 2 for t in tr])),
        laser_on_target=float(np.mean([t.laser_on_target for t in tr])),
        reasons={k_: int(v_) for k_, v_ in reasons.items() if v_}, seed_sources=dict(seeds),
    )


def _task(args: tuple) -> TrialResult:
    spec, dist, cond, k, seed, cfg = args
    trial = simulate_trial(spec, dist, cond, seed=seed, n_frames=cfg.n_frames,
                           ultrasound=None if cfg.ultrasound == "ideal" else SRF04(), ss=cfg.ss,
                           sensor=SensorParams(jpeg_quality=cfg.jpeg_quality))
    srf = cfg.ultrasound == "srf04"
    offset = cfg.srf04_offset_m if srf and cfg.srf04_offset_m is not None else 0.0
    scale = cfg.srf04_scale if srf and cfg.srf04_scale is not None else 1.0
    return evaluate_trial(trial, cfg.backend, seed, k, offset, ranger=srf, scale=scale)


def study_tasks(cfg: StudyConfig) -> list[tuple]:
    tasks = []
    objs = cfg.object_list()
    all_names = [o.name for o in all_objects()]
    for cond in cfg.conditions:
        for di, dist in enumerate(cfg.distances):
            for o in objs:
                oi = all_names.index(o.name)
                for k in range(cfg.trials):
                    tasks.append((o, float(dist), cond, k, trial_seed(cfg.seed, oi, di, cond, k), cfg))
    return tasks


class Progress:
    """A one-line progress bar on a stream (stderr by default)."""

    def __init__(self, total: int, stream=None, width: int = 30):
        self.total, self.width = total, width
        self.stream = stream if stream is not None else sys.stderr
        self.t0 = time.monotonic()
        self.done = 0

    def step(self, n: int = 1) -> None:
        self.done += n
        el = time.monotonic() - self.t0
        frac = self.done / max(self.total, 1)
        eta = el / frac - el if frac > 0 else 0.0
        bar = "#" * int(round(frac * self.width))
        self.stream.write(f"\r[{bar:<{self.width}}] {self.done}/{self.total} trials  "
                          f"{el:5.0f} s elapsed, {eta:5.0f} s left")
        if self.done >= self.total:
            self.stream.write("\n")
        self.stream.flush()


def run_study(cfg: StudyConfig, progress: bool = True,
              on_result: Callable[[TrialResult], None] | None = None) -> list[TrialResult]:
    """Run every trial of the study (in ``cfg.jobs`` processes) and return the results in order.
    With the SRF04 and no offset given, the ranger is calibrated first (``cfg.srf04_offset_m`` and
    ``cfg.srf04_scale`` are set to what calibrate_srf04 finds)."""
    cfg = calibrated(cfg)
    tasks = study_tasks(cfg)
    bar = Progress(len(tasks)) if progress else None
    results: list[TrialResult] = []
    if cfg.jobs == 1:
        it: Iterable[TrialResult] = map(_task, tasks)
        pool = None
    else:
        import multiprocessing as mp

        ctx = mp.get_context("fork" if sys.platform.startswith("linux") else "spawn")
        pool = ctx.Pool(cfg.jobs)
        it = pool.imap_unordered(_task, tasks, chunksize=1)
    try:
        for r in it:
            results.append(r)
            if on_result is not None:
                on_result(r)
            if bar is not None:
                bar.step()
    finally:
        if pool is not None:
            pool.close()
            pool.join()
    order = {(t[2], t[1], t[0].name, t[3]): i for i, t in enumerate(tasks)}
    results.sort(key=lambda r: order[(r.condition, r.distance_m, r.object, r.trial)])
    return results


# ------------------------------------------------------------------------------------------------
# summary
# ------------------------------------------------------------------------------------------------
def _acc(rs: Sequence[TrialResult]) -> dict[str, float]:
    n = len(rs)
    return {m: (100.0 * sum(r.score(m) for r in rs) / n if n else float("nan")) for m in METRICS} | {"n": n}


def _rel_errors(rs: Sequence[TrialResult], which: str, ref: str) -> np.ndarray:
    out = []
    for r in rs:
        est = r.short_m if which == "short" else r.long_m
        true = (r.nominal_short_m if which == "short" else r.nominal_long_m) if ref == "nominal" else \
            (r.silhouette_short_m if which == "short" else r.silhouette_long_m)
        if r.pred is not None and np.isfinite(est) and true > 0:
            out.append((est - true) / true)
    return np.asarray(out, dtype=np.float64)


def _err_stats(e: np.ndarray) -> dict[str, float]:
    if e.size == 0:
        return {"n": 0}
    a = np.abs(e)
    return {"n": int(e.size), "median_abs": float(np.median(a)), "median": float(np.median(e)),
            "q25": float(np.percentile(e, 25)), "q75": float(np.percentile(e, 75)),
            "p90_abs": float(np.percentile(a, 90)), "within_10pct": float(np.mean(a <= 0.10))}


CAUSES = ("no decision", "distance misread", "perspective (silhouette)", "laser spot not used", "segmentation")


def failure_cause(r: TrialResult) -> str | None:
    """Why a trial got the wrong grasp (None when right), the first that applies of:

    * no decision -- too few frames measured (no echo, no region);
    * distance misread -- the median reading is more than 10 % off the true distance;
    * perspective (silhouette) -- even a perfect segmentation (the image silhouette through the
      pinhole at the true distance) gives the wrong grasp: round objects' narrower silhouette, the
      top face seen from above, truncation by the frame;
    * laser spot not used -- most frames seeded the region from the image centre, not the spot;
    * segmentation -- the rest: the region was not the object's silhouette.
    """
    if r.correct:
        return None
    if r.pred is None:
        return "no decision"
    if r.reading_m is None or abs(r.reading_m / r.true_distance_m - 1.0) > 0.10:
        return "distance misread"
    from ..grasp import select_grasp

    if str(select_grasp(r.silhouette_short_m, r.silhouette_long_m)) != r.truth:
        return "perspective (silhouette)"
    n_seed = sum(r.seed_sources.values())
    if n_seed and r.seed_sources.get("laser", 0) < 0.5 * n_seed:
        return "laser spot not used"
    return "segmentation"


def summarise(results: Sequence[TrialResult], cfg: StudyConfig) -> dict[str, Any]:
    groups: dict[str, dict[str, float]] = {"all": _acc(results)}
    for d in cfg.distances:
        groups[f"distance {d:.2f} m"] = _acc([r for r in results if r.distance_m == d])
    for c in cfg.conditions:
        groups[f"condition {c}"] = _acc([r for r in results if r.condition == c])
        for d in cfg.distances:
            groups[f"{c} @ {d:.2f} m"] = _acc([r for r in results if r.condition == c and r.distance_m == d])
    labels = list(GRASPS) + ["none"]
    conf = np.zeros((len(GRASPS), len(labels)), dtype=int)
    for r in results:
        conf[GRASPS.index(r.truth), labels.index(r.pred if r.pred else "none")] += 1
    sizes: dict[str, Any] = {}
    for c in cfg.conditions:
        for d in cfg.distances:
            rs = [r for r in results if r.condition == c and r.distance_m == d]
            sizes[f"{c} @ {d:.2f} m"] = {
                f"{w}_vs_{ref}": _err_stats(_rel_errors(rs, w, ref))
                for w in ("short", "long") for ref in ("nominal", "silhouette")}
    per_object: dict[str, dict[str, float]] = {}
    for o in cfg.object_list():
        for c in cfg.conditions:
            for d in cfg.distances:
                rs = [r for r in results if r.object == o.name and r.condition == c and r.distance_m == d]
                if rs:
                    per_object.setdefault(o.name, {})[f"{c} @ {d:.2f} m"] = 100.0 * sum(r.correct for r in rs) / len(rs)
    fig8 = Counter()
    for r in results:
        if r.correct:
            fig8["right grasp"] += 1
        elif r.pred is not None and _TYPE[r.pred] == _TYPE[r.truth] and _SIZE[r.pred] > _SIZE[r.truth]:
            fig8["right type, larger size"] += 1
        elif r.functional:
            fig8["similar grasp (TS for B)"] += 1
        elif r.pred is None:
            fig8["no decision"] += 1
        else:
            fig8["wrong"] += 1
    reasons = Counter()
    for r in results:
        reasons.update(r.reasons)
    causes: dict[str, dict[str, int]] = {}
    for c in cfg.conditions:
        cnt = Counter(failure_cause(r) for r in results if r.condition == c)
        cnt.pop(None, None)
        causes[c] = {k: cnt.get(k, 0) for k in CAUSES}
    return {"groups": groups, "confusion": {"labels_true": list(GRASPS), "labels_pred": labels,
                                            "counts": conf.tolist()},
            "size_errors": sizes, "per_object": per_object, "failure_causes": causes, "fig8": dict(fig8), "frame_outcomes": dict(reasons),
            "sonar_on_target": float(np.mean([r.sonar_on_target for r in results])) if results else float("nan"),
            "laser_on_target": float(np.mean([r.laser_on_target for r in results])) if results else float("nan"),
            "paper": PAPER}


def format_report(summary: dict[str, Any], cfg: StudyConfig) -> str:
    L: list[str] = []
    L.append(f"cvs-embedded evaluate: {summary['groups']['all']['n']} trials "
             f"({cfg.objects} objects x {len(cfg.distances)} distances x {cfg.trials} trials x "
             f"{len(cfg.conditions)} conditions, {cfg.n_frames} frames each, ultrasound {cfg.ultrasound}, "
             f"backend {cfg.backend}, seed {cfg.seed}"
             + (f", JPEG quality {cfg.jpeg_quality}" if cfg.jpeg_quality is not None else "") + ")")
    if cfg.ultrasound == "srf04" and cfg.srf04_offset_m is not None:
        scale = 1.0 if cfg.srf04_scale is None else cfg.srf04_scale
        L.append(f"SRF04 readings corrected to (reading {-100 * cfg.srf04_offset_m:+.2f} cm) / {scale:.4f} "
                 f"(--srf04-offset/--srf04-scale; measured on the calibration {cfg.srf04_target} at 0.25-0.55 m "
                 f"unless given; --srf04-offset 0 for raw readings)")
    L.append("")
    head = f"{'':24s}" + "".join(f"{METRIC_TITLES[m]:>13s}" for m in METRICS) + f"{'trials':>8s}"
    L.append(head)
    L.append(f"{'paper (Dosen 2010)':24s}" + "".join(f"{PAPER[m]:12.0f}%" for m in METRICS) + f"{612:8d}")
    for name, g in summary["groups"].items():
        L.append(f"{name:24s}" + "".join(f"{g[m]:12.1f}%" for m in METRICS) + f"{int(g['n']):8d}")
    L.append("")
    L.append("confusion matrix (rows: Table 2 grasp, columns: decision)")
    conf = summary["confusion"]
    L.append("      " + "".join(f"{p:>5s}" for p in conf["labels_pred"]))
    for t, row in zip(conf["labels_true"], conf["counts"]):
        L.append(f"{t:>5s} " + "".join(f"{v:5d}" if v else "    ." for v in row))
    L.append("")
    L.append("size error of the decision (relative to Table 2 S x L; in brackets: to the image silhouette)")
    L.append(f"{'':24s}{'S median':>10s}{'S |med|':>9s}{'S p90':>8s}{'L median':>10s}{'L |med|':>9s}{'L p90':>8s}"
             f"{'  S vs silhouette':>18s}{'  L vs silhouette':>18s}")
    for name, st in summary["size_errors"].items():
        sn, ln = st["short_vs_nominal"], st["long_vs_nominal"]
        ss, ls = st["short_vs_silhouette"], st["long_vs_silhouette"]
        if not sn.get("n"):
            L.append(f"{name:24s} (no decisions)")
            continue
        L.append(f"{name:24s}{100 * sn['median']:+9.1f}%{100 * sn['median_abs']:8.1f}%{100 * sn['p90_abs']:7.1f}%"
                 f"{100 * ln['median']:+9.1f}%{100 * ln['median_abs']:8.1f}%{100 * ln['p90_abs']:7.1f}%"
                 f"{100 * ss['median']:+12.1f}% |{100 * ss['median_abs']:4.1f}%"
                 f"{100 * ls['median']:+11.1f}% |{100 * ls['median_abs']:4.1f}%")
    L.append("")
    L.append("per object: nine-grasp accuracy")
    cols = [f"{c} @ {d:.2f} m" for c in cfg.conditions for d in cfg.distances]
    L.append(f"{'':22s}{'':4s}" + "".join(f"{c.replace(' @ ', '@').replace(' m', ''):>14s}" for c in cols))
    grasp_of = {o.name: o.grasp for o in cfg.object_list()}
    for name, accs in summary["per_object"].items():
        L.append(f"{name:22s}{grasp_of.get(name, ''):>4s}" + "".join(f"{accs.get(c, float('nan')):13.0f}%" for c in cols))
    L.append("")
    L.append("causes of wrong grasps (trials)")
    L.append(f"{'':12s}" + "".join(f"{c:>26s}" for c in CAUSES))
    for cond, cnt in summary.get("failure_causes", {}).items():
        L.append(f"{cond:12s}" + "".join(f"{cnt.get(c, 0):26d}" for c in CAUSES))
    L.append("")
    fo = summary["frame_outcomes"]
    tot = sum(fo.values()) or 1
    L.append("frames: " + ", ".join(f"{k} {100 * v / tot:.1f}%" for k, v in sorted(fo.items(), key=lambda kv: -kv[1])))
    L.append(f"ultrasound echo from the target in {100 * summary['sonar_on_target']:.1f}% of frames; "
             f"laser spot visible on the target in {100 * summary['laser_on_target']:.1f}%")
    return "\n".join(L)


def write_outputs(results: Sequence[TrialResult], summary: dict[str, Any], cfg: StudyConfig, out: Path,
                  elapsed_s: float | None = None) -> list[Path]:
    """Write results.json, confusion.png, fig8.png and size_errors.png into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    doc = {"config": asdict(cfg), "summary": summary, "trials": [r.to_dict() for r in results]}
    if elapsed_s is not None:
        doc["elapsed_s"] = elapsed_s
    p = out / "results.json"
    with open(p, "w", encoding="utf-8") as fh:
        json.dump(doc, fh, indent=1, allow_nan=True, default=float)
    paths.append(p)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    conf = np.asarray(summary["confusion"]["counts"])
    fig, ax = plt.subplots(figsize=(7, 6))
    ax.imshow(conf / np.maximum(conf.sum(axis=1, keepdims=True), 1), cmap="Blues", vmin=0, vmax=1)
    for i in range(conf.shape[0]):
        for j in range(conf.shape[1]):
            if conf[i, j]:
                ax.text(j, i, str(conf[i, j]), ha="center", va="center", fontsize=8,
                        color="white" if conf[i, j] > 0.6 * conf[i].sum() else "black")
    ax.set_xticks(range(conf.shape[1]), summary["confusion"]["labels_pred"])
    ax.set_yticks(range(conf.shape[0]), summary["confusion"]["labels_true"])
    ax.set_xlabel("decision")
    ax.set_ylabel("Table 2 grasp")
    g = summary["groups"]["all"]
    ax.set_title(f"Confusion ({int(g['n'])} trials; nine grasps {g['nine']:.1f}%)")
    fig.tight_layout()
    p = out / "confusion.png"
    fig.savefig(p, dpi=110)
    plt.close(fig)
    paths.append(p)

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 5))
    cats = ["right grasp", "right type, larger size", "similar grasp (TS for B)", "wrong", "no decision"]
    vals = [summary["fig8"].get(c, 0) for c in cats]
    colors = ["0.35", "0.6", "0.8", "#c0392b", "#e67e22"]
    nz = [(c, v, col) for c, v, col in zip(cats, vals, colors) if v]
    # the shares go in the legend: the small wedges' labels would overlap on the pie
    wedges, _ = a1.pie([v for _, v, _ in nz], colors=[col for *_, col in nz], startangle=90, counterclock=False,
                       wedgeprops={"edgecolor": "white", "linewidth": 0.8})
    a1.legend(wedges, [f"{c}: {100 * v / max(sum(vals), 1):.1f} %" for c, v, _ in nz], loc="lower center",
              bbox_to_anchor=(0.5, -0.18), fontsize=9, frameon=False)
    a1.set_title("Estimation outcome (cf. the paper's Fig. 8: 84 / 3 / 3 %)")
    groups = [k for k in summary["groups"] if k.startswith("condition") or k.startswith("distance")]
    x = np.arange(len(groups) + 1)
    w = 0.2
    for i, m in enumerate(("nine", "functional", "type")):
        ys = [PAPER[m]] + [summary["groups"][k][m] for k in groups]
        a2.bar(x + (i - 1) * w, ys, w, label=METRIC_TITLES[m])
    a2.set_xticks(x, ["paper"] + [k.replace("condition ", "").replace("distance ", "") for k in groups], rotation=20)
    a2.set_ylim(0, 118)
    a2.set_yticks(range(0, 101, 20))
    a2.set_ylabel("%")
    a2.legend(loc="upper center", ncol=3, fontsize=9, frameon=False)
    a2.set_title("Accuracy by condition and distance")
    fig.tight_layout()
    p = out / "fig8.png"
    fig.savefig(p, dpi=110)
    plt.close(fig)
    paths.append(p)

    fig, axs = plt.subplots(1, 2, figsize=(11, 4))
    for ax, which in zip(axs, ("short", "long")):
        for c in cfg.conditions:
            e = _rel_errors([r for r in results if r.condition == c], which, "nominal")
            if e.size:
                ax.hist(np.clip(100 * e, -60, 60), bins=48, range=(-60, 60), histtype="step", label=c)
        ax.axvline(0, color="k", lw=0.8)
        ax.set_xlabel(f"relative error of {'S' if which == 'short' else 'L'} vs Table 2 [%] (clipped at ±60)")
        ax.set_ylabel("trials")
        ax.legend()
    fig.tight_layout()
    p = out / "size_errors.png"
    fig.savefig(p, dpi=110)
    plt.close(fig)
    paths.append(p)
    return paths
