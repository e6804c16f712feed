"""The paper's "reach, pick up and place" experiment, closed loop, in simulation.

Virtual subjects (:mod:`cvs_embedded.io.virtual_user`) aim at the Table 2 objects of a simulated
scene, trigger with their extensors, reach, close with their flexors, transport and release; the
:class:`~cvs_embedded.controller.Controller` runs the real code paths (EMG decoder and state machine
in the C++ core, the vision core, the hand protocol and driver) against the firmware simulator running
as its own process on a pseudo-terminal. The hand simulator's physics decides whether the object is
held (contact, force, friction, mass).

Time: the controller runs on the EMG sample clock, paced against the wall clock at ``speed`` x real
time; the firmware simulator runs at the same speed.
"""
from __future__ import annotations

import math
import statistics
import time
from dataclasses import asdict, dataclass
from typing import Callable, Optional, Sequence

import numpy as np

from .config import Config, load_config
from .control.emg import calibrate_channel, calibrated_params
from .control.state import State
from .controller import Controller, EventLog
from .io.scene_sim import SceneCamera, SceneUltrasound, Sim3dScene, SyntheticScene, TargetObject, table2_objects
from .io.virtual_user import SubjectProfile, VirtualEmg, simulate_calibration

__all__ = ["TrialResult", "run_experiment", "summarise", "format_table", "PAPER", "write_plots",
           "grasp_fits", "contact_positions"]

# The paper's figures (Dosen et al. 2010): 13 subjects, 612 trials.
PAPER = {
    "estimation_pct": 84.0,           # grasp type and size both right
    "functional_pct": 90.0,           # right, or wrong but good enough for the task
    "accomplished_pct": 100.0 * (1 - (27 + 20) / (13 * 36)),  # failures in blocks 1+2 of 13 subjects
    "time_s": 17.0,                   # median time per task, block 1 (14.9 s in block 2)
    "latency_s": 4.0,                 # trigger to preshape
}

DISTANCES_M = {"A1": 0.30, "A2": 0.45}   # the two target locations
_SIZE_ORDER = {"PL": 2, "PM": 1, "PS": 0, "LL": 2, "LM": 1, "LS": 0, "TM": 1, "TS": 0, "B": 0}
_TYPE = {"PL": "palmar", "PM": "palmar", "PS": "palmar", "LL": "lateral", "LM": "lateral", "LS": "lateral",
         "TM": "3-digit", "TS": "3-digit", "B": "pinch"}


def grasp_aperture_m(grasp: str, cfg: Config) -> float:
    """Largest object (short axis) a grasp's preshape opens around, from the rule thresholds."""
    t = cfg.thresholds_m
    h = cfg.hand
    return {
        "PL": 1.2 * h.max_aperture_palmar_m, "PM": t["palmar_medium_short_m"], "PS": t["palmar_small_short_m"],
        "LL": h.max_aperture_lateral_m, "LM": t["lateral_medium_short_m"], "LS": t["lateral_small_short_m"],
        "TM": t["large_long_m"], "TS": t["tripod_small_short_m"], "B": t["pinch_long_m"],
    }[grasp]


def grasp_fits(grasp: str, obj: TargetObject, cfg: Config, slack: float = 1.1) -> bool:
    return obj.short_m <= slack * grasp_aperture_m(grasp, cfg)


def contact_positions(grasp: str, obj: TargetObject, cfg: Config, preshape_pct: Sequence[float],
                      force_pct: Sequence[float]) -> list[Optional[float]]:
    """Where each finger touches the object [% flexion]: fingers taking part in the grasp close from
    their preshape until the aperture equals the object's short axis; the others miss (None)."""
    a = grasp_aperture_m(grasp, cfg)
    frac = min(max(1.0 - obj.short_m / a, 0.0), 1.0)
    out: list[Optional[float]] = []
    for i in range(6):
        if i == 5 or force_pct[i] <= 0:
            out.append(None)
        else:
            p0 = preshape_pct[i]
            out.append(float(min(99.0, p0 + (100.0 - p0) * frac)))
    return out


@dataclass
class TrialResult:
    subject: str
    block: int
    trial: int
    object: str
    expected: str
    estimated: Optional[str]
    estimate_ok: bool
    functional_ok: bool
    accomplished: bool
    time_s: float
    latency_s: Optional[float]      # trigger sample -> last byte of the preshape command
    detect_delay_s: Optional[float]  # true EMG onset -> trigger sample (MAV window + debounce)
    attempts: int
    failure: str = ""


def _functional(expected: str, got: Optional[str]) -> bool:
    """The paper's 'good enough': same type with the same or a larger size, or 3-digit small for a
    2-digit object."""
    if got is None:
        return False
    if got == expected:
        return True
    if _TYPE[got] == _TYPE[expected] and _SIZE_ORDER[got] > _SIZE_ORDER[expected]:
        return True
    return (expected, got) in (("B", "TS"),)


def _world_call(st: dict, fn: Callable[[], object]) -> bool:
    """A call the simulated world makes on the hand (placing the object, reading its state): a link
    error fails the trial, it does not stop the experiment."""
    from .hand.errors import HandError

    try:
        fn()
        return True
    except HandError as exc:
        st["failure"] = st["failure"] or f"hand link: {exc}"
        return False


class _World:
    """Schedules the virtual user's actions on the EMG clock."""

    def __init__(self) -> None:
        self.todo: list[tuple[float, Callable[[], None]]] = []

    def at(self, t: float, fn: Callable[[], None]) -> None:
        self.todo.append((t, fn))
        self.todo.sort(key=lambda x: x[0])

    def run_due(self, now: float) -> None:
        while self.todo and self.todo[0][0] <= now:
            _, fn = self.todo.pop(0)
            fn()


def run_experiment(*, subjects: Sequence[SubjectProfile], blocks: Sequence[str] = ("A1", "A2"),
                   objects: Optional[Sequence[TargetObject]] = None, mode: str = "rolling",
                   config: Config | str | None = None, hand=None, speed: float = 8.0, seed: int = 0,
                   camera_size: tuple[int, int] = (640, 480), progress: Optional[Callable[[TrialResult], None]] = None,
                   max_trial_s: float = 45.0, scene: str = "sim3d", condition: str = "plain") -> list[TrialResult]:
    """Run ``len(subjects) x len(blocks) x len(objects)`` trials. ``hand`` is a connected
    :class:`cvs_embedded.hand.Hand` (on the firmware simulator for ``sim_set_object``). ``scene`` is
    ``"sim3d"`` (the accuracy study's 3-D scene and SRF04 model) or ``"synthetic"`` (flat shaded
    silhouettes, faster)."""
    if scene not in ("sim3d", "synthetic"):
        raise ValueError(f"scene must be 'sim3d' or 'synthetic', got {scene!r}")
    from . import Camera, Vision

    cfg = load_config(config)
    objs = list(objects) if objects is not None else table2_objects()
    cam = Camera().scaled(*camera_size)
    vision = Vision(cam, cfg)
    rng = np.random.default_rng(seed)
    results: list[TrialResult] = []
    for si, prof in enumerate(subjects):
        # per-subject calibration: rest and maximal contraction -> thresholds
        cal = simulate_calibration(prof, seed=seed * 1000 + si)
        ep = calibrated_params(cfg.emg, calibrate_channel(*cal["flexor"], cfg.emg),
                               calibrate_channel(*cal["extensor"], cfg.emg))
        user = VirtualEmg(prof, sample_rate_hz=ep.sample_rate_hz, seed=seed * 1000 + si + 1)
        world = (Sim3dScene(cam, seed=seed * 1000 + si + 2, condition=condition) if scene == "sim3d"
                 else SyntheticScene(cam, seed=seed * 1000 + si + 2))
        ctl: Controller
        clock = lambda: ctl.perceive_t_s  # noqa: E731
        ctl = Controller(emg=user, vision=vision, hand=hand, camera=SceneCamera(world, clock),
                         ultrasound=SceneUltrasound(world, clock), config=cfg, mode=mode, emg_params=ep)
        ctl.step()
        anchor = [time.monotonic(), ctl.now_s]

        def pace() -> None:
            # keep the EMG clock at `speed` x wall time, the firmware simulator's rate; after a stall
            # (rendering a trial's frames) re-anchor instead of running ahead of the hand to catch up
            ahead = (ctl.now_s - anchor[1]) / speed - (time.monotonic() - anchor[0])
            if ahead > 0.002:
                time.sleep(ahead)
            elif ahead < -0.02:
                anchor[0], anchor[1] = time.monotonic(), ctl.now_s

        # the subject's whole session, planned ahead so that the scene can render it in the background
        plan = []
        for bi, block in enumerate(blocks):
            for ti, oi in enumerate(rng.permutation(len(objs))):
                plan.append((bi, ti, objs[oi], DISTANCES_M.get(block, 0.4), bool(rng.random() < prof.aim_skill)))
        prefetch = getattr(world, "prefetch", None)
        ahead = 2
        try:
            for _, _, obj, dist, good in plan[:ahead]:
                if prefetch:
                    prefetch(obj, dist, good)
            for k, (bi, ti, obj, dist, good) in enumerate(plan):
                if prefetch and k + ahead < len(plan):
                    _, _, o2, d2, g2 = plan[k + ahead]
                    prefetch(o2, d2, g2)
                r = _run_trial(ctl, user, world, prof, obj, dist, cfg, hand, rng, pace, max_trial_s, first_aim_good=good)
                r.subject, r.block, r.trial = prof.name, bi + 1, ti + 1
                results.append(r)
                if progress is not None:
                    progress(r)
        finally:
            if hasattr(world, "close"):
                world.close()
    return results


def _run_trial(ctl: Controller, user: VirtualEmg, scene, prof: SubjectProfile,
               obj: TargetObject, distance_m: float, cfg: Config, hand, rng, pace, max_trial_s: float,
               first_aim_good: bool = True) -> TrialResult:
    world = _World()
    log: EventLog = ctl.log
    n_log = len(log.events)
    t_cue = ctl.now_s + 0.5
    aim = float(rng.uniform(*prof.aim_s))
    st = {"attempts": 0, "estimated": None, "accomplished": False, "t_open": None, "failure": "",
          "fits": True, "onset": None, "placed": False, "done": False}

    def react() -> float:
        return max(0.1, float(rng.normal(prof.reaction_s, prof.reaction_sd_s)))

    def aim_and_trigger(t_start: float, aim_s: float) -> None:
        good = first_aim_good if st["attempts"] == 0 else bool(rng.random() < prof.aim_skill)
        scene.set_trial(obj, distance_m, t_start, t_start + 0.6 * aim_s, aim_good=good)
        t_trig = t_start + aim_s
        st["attempts"] += 1
        st["onset"] = t_trig
        user.contract("extensor", t_trig)

    world.at(t_cue, lambda: aim_and_trigger(t_cue, aim))

    def on_preshape(t: float, grasp: str) -> None:
        st["estimated"] = grasp
        t_reach = t + react() + prof.reach_s
        world.at(t_reach, lambda: reach_done(grasp))

    def reach_done(grasp: str) -> None:
        fits = grasp_fits(grasp, obj, cfg)
        st["fits"] = fits
        miss_p = 0.04 if obj.short_m < 0.02 else 0.01   # hand placed badly around the object
        if fits and rng.random() >= miss_p and hand is not None and hasattr(hand, "sim_set_object"):
            e = hand.grasp(grasp)
            contacts = contact_positions(grasp, obj, cfg, e.preshape_pct, e.force_pct)
            if _world_call(st, lambda: hand.sim_set_object(contacts, mass_g=int(obj.mass_g), friction=0.8,
                                                           lift_delay_ms=400)):
                st["placed"] = True
        elif not fits:
            st["failure"] = "grasp too small for the object"
        else:
            st["failure"] = "hand positioned badly"
        user.contract("flexor", ctl.now_s + 0.05)

    def on_close(t: float) -> None:
        world.at(t + ctl.cp.grasp_settle_s + prof.transport_s, release)

    def release() -> None:
        if st["placed"] and hand is not None:
            try:
                flags = int(hand.status().object_flags)
            except Exception as exc:  # noqa: BLE001 - a link error is a failed trial, not a crash
                flags = 0
                st["failure"] = f"hand status: {exc}"
            from .hand.protocol import ObjectFlag

            held = bool(flags & ObjectFlag.LIFTED) and not flags & ObjectFlag.DROPPED
            st["accomplished"] = held
            if not held and not st["failure"]:
                st["failure"] = "object dropped" if flags & ObjectFlag.DROPPED else "object not lifted"
        user.contract("extensor", ctl.now_s + 0.05)

    def on_open(t: float) -> None:
        st["t_open"] = t
        if st["placed"] and hand is not None:
            world.at(t + 1.0, lambda: _world_call(st, lambda: hand.sim_set_object(None)))

    def on_failed_estimate(t: float) -> None:
        if st["attempts"] >= 3:
            st["failure"] = "no estimate after 3 attempts"
            st["done"] = True
            return
        world.at(t + react(), lambda: aim_and_trigger(ctl.now_s, 1.0 + float(rng.uniform(0, 0.5))))

    seen = n_log
    t_end = t_cue + max_trial_s
    while True:
        ctl.step()
        world.run_due(ctl.now_s)
        for e in log.events[seen:]:
            if e["kind"] == "command":
                if e["action"] == "PRESHAPE":
                    on_preshape(e["t_s"], e["grasp"])
                elif e["action"] == "CLOSE":
                    on_close(e["t_s"])
                elif e["action"] == "OPEN":
                    on_open(e["t_s"])
            elif e["kind"] == "transition" and e["action"] == "CANCEL_ESTIMATE":
                on_failed_estimate(e["t_s"])
        seen = len(log.events)
        pace()
        if st["t_open"] is not None and ctl.state is State.IDLE and not world.todo:
            break
        if st["done"] and ctl.state is State.IDLE and not world.todo:
            break
        if ctl.now_s > t_end:
            st["failure"] = st["failure"] or "trial timed out"
            for _ in ctl.sm.reset(ctl.now_s):
                pass
            if hand is not None:
                _world_call(st, hand.neutral)
                if st["placed"]:
                    _world_call(st, lambda: hand.sim_set_object(None))
            break
    trial_events = log.events[n_log:]
    lat = [e for e in trial_events if e["kind"] == "latency"]
    trig = [e for e in trial_events if e["kind"] == "transition" and e["action"] == "START_ESTIMATE"]
    est = st["estimated"]
    ok = est == obj.grasp
    return TrialResult(
        subject="", block=0, trial=0, object=obj.name, expected=obj.grasp, estimated=est, estimate_ok=ok,
        functional_ok=_functional(obj.grasp, est), accomplished=bool(st["accomplished"]),
        time_s=(st["t_open"] - t_cue) if st["t_open"] is not None else float("nan"),
        latency_s=lat[-1]["wire_latency_s"] if lat else None,
        detect_delay_s=(trig[-1]["t_s"] - st["onset"]) if trig and st["onset"] is not None else None,
        attempts=st["attempts"], failure="" if st["accomplished"] else st["failure"])


# ------------------------------------------------------------------------------------------
# summaries, table, plots
# ------------------------------------------------------------------------------------------
def _pct(xs) -> float:
    xs = list(xs)
    return 100.0 * sum(xs) / len(xs) if xs else float("nan")


def _median(xs) -> float:
    xs = [x for x in xs if x is not None and not (isinstance(x, float) and math.isnan(x))]
    return statistics.median(xs) if xs else float("nan")


def summarise(results: Sequence[TrialResult]) -> dict[str, dict[str, float]]:
    groups: dict[str, list[TrialResult]] = {}
    for r in results:
        groups.setdefault(r.subject, []).append(r)
    groups["all"] = list(results)
    out = {}
    for k, rs in groups.items():
        out[k] = {
            "trials": len(rs),
            "estimation_pct": _pct(r.estimate_ok for r in rs),
            "functional_pct": _pct(r.functional_ok for r in rs),
            "accomplished_pct": _pct(r.accomplished for r in rs),
            "time_s": _median(r.time_s for r in rs if r.accomplished),
            "latency_ms": 1e3 * _median(r.latency_s for r in rs),
            "latency_p95_ms": 1e3 * (float(np.percentile([r.latency_s for r in rs if r.latency_s is not None], 95))
                                     if any(r.latency_s is not None for r in rs) else float("nan")),
            "detect_ms": 1e3 * _median(r.detect_delay_s for r in rs),
        }
    return out


def format_table(summary: dict[str, dict[str, float]], mode: str) -> str:
    head = (f"{'subject':<8} {'trials':>6} {'estim.%':>8} {'funct.%':>8} {'tasks%':>7} {'time s':>7} "
            f"{'trig->preshape ms':>18} {'p95 ms':>7} {'onset->trig ms':>15}")
    lines = [head, "-" * len(head)]

    def row(name, s):
        return (f"{name:<8} {s['trials']:>6} {s['estimation_pct']:>8.1f} {s['functional_pct']:>8.1f} "
                f"{s['accomplished_pct']:>7.1f} {s['time_s']:>7.1f} {s['latency_ms']:>18.1f} "
                f"{s['latency_p95_ms']:>7.1f} {s['detect_ms']:>15.1f}")

    for k, s in summary.items():
        if k != "all":
            lines.append(row(k, s))
    lines.append("-" * len(head))
    lines.append(row("all", summary["all"]))
    p = PAPER
    lines.append(f"{'paper':<8} {612:>6} {p['estimation_pct']:>8.1f} {p['functional_pct']:>8.1f} "
                 f"{p['accomplished_pct']:>7.1f} {p['time_s']:>7.1f} {1e3 * p['latency_s']:>18.0f} {'':>7} {'':>15}")
    lines.append(f"(estimation mode: {mode}; time = median cue-to-release of accomplished trials; "
                 f"latency = EMG trigger sample to last byte of the preshape command on the pty)")
    return "\n".join(lines)


def write_plots(results: Sequence[TrialResult], summary: dict, out_dir, mode: str) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from pathlib import Path

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    subs = [k for k in summary if k != "all"]
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.8))
    x = np.arange(len(subs))
    ax[0].bar(x - 0.2, [summary[s]["estimation_pct"] for s in subs], 0.4, label="estimation")
    ax[0].bar(x + 0.2, [summary[s]["accomplished_pct"] for s in subs], 0.4, label="task accomplished")
    ax[0].axhline(PAPER["estimation_pct"], ls="--", c="k", lw=0.8, label="paper estimation 84 %")
    ax[0].set_xticks(x, subs, rotation=60)
    ax[0].set_ylabel("%")
    ax[0].set_ylim(0, 105)
    ax[0].legend(fontsize=7, loc="lower left")
    times = [r.time_s for r in results if r.accomplished]
    ax[1].hist(times, bins=20)
    ax[1].axvline(PAPER["time_s"], ls="--", c="k", lw=0.8, label="paper median 17 s")
    ax[1].set_xlabel("time per accomplished trial [s]")
    ax[1].legend(fontsize=7)
    lat = [1e3 * r.latency_s for r in results if r.latency_s is not None]
    ax[2].hist(lat, bins=20)
    ax[2].set_xlabel(f"trigger -> preshape on the wire [ms] ({mode})")
    fig.tight_layout()
    p1 = out / f"demo_{mode}.png"
    fig.savefig(p1, dpi=110)
    plt.close(fig)
    return [str(p1)]


def results_to_rows(results: Sequence[TrialResult]) -> list[dict]:
    return [asdict(r) for r in results]


