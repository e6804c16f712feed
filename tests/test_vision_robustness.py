"""The vision core's robustness stages on rendered 3-D scenes (cvs_embedded.sim), each checked
against the same scene with the stage switched off, so that every test shows what the stage is for:
the target's parts in clutter, the cast shadow and top face on plain scenes, and the distance
consensus over the ten readings of a decision. Both backends must agree on all of it."""
from __future__ import annotations

import numpy as np
import pytest

import cvs_embedded as cvs
from cvs_embedded import sim
from cvs_embedded.sim.trials import simulate_trial
from cvs_embedded.sim.ultrasound import SRF04

CAM = cvs.Camera()


def _frames(name: str, distance: float, condition: str, seed: int, n: int = 2):
    trial = simulate_trial(sim.get_object(name), distance, condition, seed=seed, n_frames=n, ultrasound=None)
    return trial


def _measure(vision: cvs.Vision, trial) -> list[cvs.Measurement]:
    return [vision.measure(f.image, f.truth.distance_m) for f in trial.frames]


# study seeds (cvs_embedded.sim.study.trial_seed(0, ...)) of scenes where another object touches
# the target in the image
CLUTTER = [("Light bulb box", 0.30, 1294443643), ("Lego element", 0.30, 2229290001)]


@pytest.fixture(scope="module")
def clutter_trials():
    return {name: _frames(name, d, "clutter", seed, n=3) for name, d, seed in CLUTTER}


@pytest.mark.parametrize("name", [c[0] for c in CLUTTER])
def test_clutter_target_is_the_object_under_the_laser_not_its_neighbours(clutter_trials, name):
    trial = clutter_trials[name]
    grouped = _measure(cvs.Vision(CAM), trial)
    filled = _measure(cvs.Vision(CAM, config={"vision": {"part_grouping": False}}), trial)
    # (the laser spot is not always found in clutter: those frames seed at the image centre)
    lit = [i for i, m in enumerate(grouped) if m.seed_source == "laser"]
    assert len(lit) >= 2
    for i in lit:
        m, f, t = grouped[i], filled[i], trial.frames[i].truth
        assert m.found and f.found
        # the object itself: S and L within 10 % of its silhouette ...
        assert m.short_m == pytest.approx(t.silhouette_short_m, rel=0.10)
        assert m.long_m == pytest.approx(t.silhouette_long_m, rel=0.10)
        # ... where the fill-based region took in the neighbour (more than half again as long)
        assert f.long_m > 1.5 * t.silhouette_long_m


def test_a_bottle_keeps_its_neck_among_its_parts():
    # the Big bottle in clutter at 0.30 m (cut by the top of the frame): its parts are grown from
    # the label under the laser; the shoulder, the neck and the cap above it make an outline far
    # from convex, but they are centred on the body, so they are the bottle's
    # (the study's trial: its frames as rendered with the SRF04 model, measured at the true distance)
    trial = simulate_trial(sim.get_object("Big bottle"), 0.30, "clutter", seed=3859242851, n_frames=10,
                           ultrasound=SRF04())
    a, b = cvs.Vision(CAM), cvs.Vision(CAM, backend="opencv")
    ms = _measure(a, trial)
    sil = np.median([f.truth.silhouette_long_m for f in trial.frames])
    assert all(m.found for m in ms)
    assert np.median([m.long_m for m in ms]) == pytest.approx(sil, rel=0.06)
    assert np.median([m.short_m for m in ms]) == pytest.approx(0.08, rel=0.06)
    for f, m in zip(trial.frames, ms):
        assert b.measure(f.image, f.truth.distance_m).long_px == pytest.approx(m.long_px, abs=1e-3)


@pytest.mark.parametrize("name", [c[0] for c in CLUTTER])
def test_backends_agree_on_the_parts(clutter_trials, name):
    a, b = cvs.Vision(CAM), cvs.Vision(CAM, backend="opencv")
    for frame in clutter_trials[name].frames:
        ma = a.measure(frame.image, frame.truth.distance_m)
        mb = b.measure(frame.image, frame.truth.distance_m)
        assert ma.found == mb.found and ma.reason == mb.reason
        if not ma.found:
            continue
        np.testing.assert_array_equal(a.target_mask(), b.target_mask())
        assert ma.short_px == pytest.approx(mb.short_px, abs=1e-3)
        assert ma.long_px == pytest.approx(mb.long_px, abs=1e-3)


def test_a_ball_in_front_of_clutter_without_a_face_under_the_spot_is_the_ball():
    # the tennis ball at 0.50 m in clutter (the study's trial, seed 0): a bottle stands behind it and
    # a box beside it, all three one region of the fill. At the first threshold the ball's shading
    # is edge through and through, so the spot has no face to grow the ball's parts from; the
    # attempt at 2.5 times the threshold gives it one, and the region is the ball alone
    # (before: S 10.7 cm, L 14.7 cm, a palmar grasp)
    trial = simulate_trial(sim.get_object("Tennis ball"), 0.50, "clutter", seed=954108764, n_frames=4,
                           ultrasound=SRF04())
    a, b = cvs.Vision(CAM), cvs.Vision(CAM, backend="opencv")
    thresholds = []
    for f in trial.frames:
        m = a.measure(f.image, f.truth.distance_m)
        thresholds.append(m.edge_threshold)
        assert m.found and m.seed_source == "laser"
        assert m.short_m == pytest.approx(f.truth.silhouette_short_m, rel=0.06)
        assert m.long_m == pytest.approx(f.truth.silhouette_long_m, rel=0.06)
        mb = b.measure(f.image, f.truth.distance_m)
        assert (mb.short_px, mb.long_px, mb.edge_threshold) == pytest.approx((m.short_px, m.long_px, m.edge_threshold),
                                                                            abs=1e-3)
    # measured at the raised threshold (2.5 x the scene's 48)
    assert max(thresholds) == pytest.approx(2.5 * 48.0, rel=1e-4)


def test_cast_shadow_and_square_outline_do_not_widen_a_cup():
    # the Big cup 8 x 9 cm at 0.30 m casts a soft shadow beside its base; its nearly square
    # outline gives its moments no orientation of their own
    trial = _frames("Big cup", 0.30, "plain", seed=7)
    ms = _measure(cvs.Vision(CAM), trial)
    off = _measure(cvs.Vision(CAM, config={"vision": {"shadow_rejection": False, "face_refinement": False}}), trial)
    for m in ms:
        assert m.found
        assert m.short_m == pytest.approx(0.080, rel=0.06)  # nominal S, with the round-object correction
        assert abs(abs(m.angle_rad) - np.pi / 2) < np.radians(5)  # upright
    assert np.median([m.short_m for m in off]) > np.median([m.short_m for m in ms])


def test_top_face_of_a_flat_box_is_not_its_height():
    # Pen box 1 (2.5 cm high, lying) seen from 8 cm above the table shows its top face too
    trial = _frames("Pen box 1", 0.30, "plain", seed=3, n=4)
    ms = _measure(cvs.Vision(CAM), trial)
    off = _measure(cvs.Vision(CAM, config={"vision": {"face_refinement": False, "slice_widths": False}}), trial)
    for m, f in zip(ms, off):
        assert m.found and f.found
        assert abs(m.short_m - 0.025) < abs(f.short_m - 0.025)  # nearer the box's height
        assert f.short_m > 0.028                                 # the outline: height + top face
    assert str(cvs.select_grasp(float(np.median([m.short_m for m in ms])),
                                float(np.median([m.long_m for m in ms])))) == "LM"


@pytest.mark.parametrize("name,seed", [("Lego element", 11), ("Big cup", 13)])
def test_upright_object_is_as_tall_as_its_front_face(name, seed):
    # seen from 8 cm above the table, an upright box shows its top face, a cup the far half of its
    # rim, above its front: the outline is 3-10 % taller than the object; the face under the laser
    # is its height
    trial = _frames(name, 0.30, "plain", seed=seed, n=4)
    on = np.median([m.long_m for m in _measure(cvs.Vision(CAM), trial)])
    off = np.median([m.long_m for m in _measure(cvs.Vision(CAM, config={"vision": {"face_refinement": False}}),
                                                trial)])
    sil = np.median([f.truth.silhouette_long_m for f in trial.frames])
    assert off > 1.03 * sil
    assert abs(on / sil - 1) < 0.5 * (off / sil - 1)


@pytest.mark.parametrize("name,seed", [("Pen", 2439411649), ("Felt-tip pen 1", 2530722537)])
def test_lying_pen_is_measured_slice_by_slice(name, seed):
    # a pen 1 cm thick at 0.30 m (about 19 px) with its shadow along its base: the outline of the
    # region is 4-7 px thicker in some frames; the median thickness of its slices is not
    trial = _frames(name, 0.30, "plain", seed=seed, n=6)
    vs = {b: cvs.Vision(CAM, backend=b) for b in ("portable", "opencv")}
    ms = _measure(vs["portable"], trial)
    off = _measure(cvs.Vision(CAM, config={"vision": {"slice_widths": False}}), trial)
    sil = [f.truth.silhouette_short_m for f in trial.frames]
    assert all(m.found for m in ms)
    # (a frame whose slices mostly lack an interior falls back to the outline)
    assert sum(abs(m.short_m / s - 1) < 0.12 for m, s in zip(ms, sil)) >= 5
    assert np.median([m.short_m for m in ms]) == pytest.approx(np.median(sil), rel=0.06)
    # the worst frame: the outline 17 % thick or more, the slices within a third of that (the median
    # alone no longer tells them apart for the pen, whose thickest outlines the faceless retry at
    # 2.5 times the threshold now measures without their shadow)
    on_worst = max(abs(m.short_m / s - 1) for m, s in zip(ms, sil))
    off_worst = max(abs(f.short_m / s - 1) for f, s in zip(off, sil))
    assert off_worst > 0.17 and on_worst < off_worst / 3
    for f, m in zip(trial.frames, ms):
        mb = vs["opencv"].measure(f.image, f.truth.distance_m)
        assert mb.short_px == pytest.approx(m.short_px, abs=1e-3)


def test_estimate_measures_misread_frames_at_the_agreed_distance():
    # a tennis ball at 0.50 m: in most frames the wall behind answered the SRF04 first
    trial = _frames("Tennis ball", 0.50, "plain", seed=11, n=10)
    frames = [f.image for f in trial.frames]
    true_d = [f.truth.distance_m for f in trial.frames]
    readings = [d if i in (2, 6, 8) else 0.866 for i, d in enumerate(true_d)]
    d = cvs.Vision(CAM).estimate(frames, readings)
    assert str(d.grasp) == "TM"
    assert d.short_m == pytest.approx(0.06, rel=0.1)
    # every frame was measured at the three agreeing readings' median
    agreed = float(np.median([readings[i] for i in (2, 6, 8)]))
    assert all(m.distance_m == pytest.approx(agreed, abs=1e-6) or m.distance_m == pytest.approx(r, abs=1e-6)
               for m, r in zip(d.measurements, readings))
    assert sum(m.distance_m == pytest.approx(agreed, abs=1e-6) for m in d.measurements) >= 7
    off = cvs.Vision(CAM, config={"vision": {"distance_consensus": False}}).estimate(frames, readings)
    assert off.short_m > 1.5 * d.short_m  # sized at the wall's distance
    assert str(off.grasp) != "TM"


def test_thin_dark_pen_at_half_a_metre_keeps_its_length():
    # a pen 1 x 13 cm at 0.50 m is 11 px thick: its black body is all edge band, and its inner
    # (non-edge) pixels stop short of its ends; the extent must not average with them
    trial = _frames("Pen", 0.50, "plain", seed=594318345, n=3)
    for m, frame in zip(_measure(cvs.Vision(CAM), trial), trial.frames):
        assert m.found
        assert m.long_m == pytest.approx(frame.truth.silhouette_long_m, rel=0.06)
        assert m.short_m < 0.0175  # lateral small
    for backend in ("portable", "opencv"):
        d = cvs.Vision(CAM, backend=backend).estimate([f.image for f in trial.frames],
                                                      [f.truth.distance_m for f in trial.frames])
        assert str(d.grasp) == "LS"


@pytest.mark.parametrize("backend", ["portable", "opencv"])
def test_the_base_on_the_table_overrules_an_echo_from_the_wall(backend):
    # a 1 x 1.5 cm rubber 0.30 m away, sized at 0.85 m (the wall's echo, as the SRF04 reads past
    # a target this small): with the lens' height above the table known, the row of its base
    # says it is near, and it is sized there
    trial = _frames("Rubber 1", 0.30, "plain", seed=11)
    rig = {"vision": {"camera_height_m": sim.Rig().camera_height_m}}
    checked = cvs.Vision(CAM, config=rig, backend=backend)
    blind = cvs.Vision(CAM, backend=backend)
    for f in trial.frames:
        m = checked.measure(f.image, 0.85)
        b = blind.measure(f.image, 0.85)
        assert m.found and b.found
        assert m.distance_from_image and not b.distance_from_image
        assert m.distance_m == pytest.approx(f.truth.distance_m, rel=0.12)
        assert b.distance_m == pytest.approx(0.85)
        assert b.long_m > 2.3 * m.long_m  # sized at the wall: a 4 cm object, not a rubber
        assert m.long_m == pytest.approx(0.015, rel=0.25)
        # a reading near the truth (or short of it) is left as it is
        near = checked.measure(f.image, f.truth.distance_m * 1.1)
        assert not near.distance_from_image
        assert near.distance_m == pytest.approx(f.truth.distance_m * 1.1)


# study seeds (cvs_embedded.sim.study.trial_seed(0, ...)) of the scenes below, rendered with the
# SRF04 model as the study renders them and measured at the true distance
def _study_frames(name: str, distance: float, condition: str, seed: int, n: int = 3):
    return simulate_trial(sim.get_object(name), distance, condition, seed=seed, n_frames=n, ultrasound=SRF04())


def _two_engines(trial, backend, with_vision: dict, without_vision: dict):
    """Engines with the ``[vision]`` settings ``with_vision`` and ``without_vision``, and each
    frame of ``trial`` measured by both at its true distance: (with, without, [(m_with, m_without), ...])."""
    v = cvs.Vision(CAM, config={"vision": with_vision}, backend=backend)
    other = cvs.Vision(CAM, config={"vision": without_vision}, backend=backend)
    pairs = [(v.measure(f.image, f.truth.distance_m), other.measure(f.image, f.truth.distance_m)) for f in trial.frames]
    return v, other, pairs


def _with_and_without_rig(trial, backend):
    """Engines that know the study rig's lens height and that do not: (rig, blind, pairs)."""
    return _two_engines(trial, backend, {"camera_height_m": sim.Rig().camera_height_m}, {})


def _grasp_of(v, trial):
    """The grasp the trial's frames decide on (Vision.estimate at each frame's true distance)."""
    return str(v.estimate([f.image for f in trial.frames], [f.truth.distance_m for f in trial.frames]).grasp)


def test_a_pen_touching_a_bottle_is_split_from_it_by_thickness():
    # a pen 1 x 13 cm at 0.50 m in clutter, its end against the base of a bottle standing behind
    # it: its 11 px are edge band through and through under the spot (no face), and the fill joins
    # it to the bottle. The thin part under the spot is taken apart from the thicker bottle.
    trial = _study_frames("Pen", 0.50, "clutter", seed=3227196737)
    a, b = cvs.Vision(CAM), cvs.Vision(CAM, backend="opencv")
    joined = cvs.Vision(CAM, config={"vision": {"part_grouping": False}})
    for f in trial.frames:
        t = f.truth
        m, mb, mj = (v.measure(f.image, t.distance_m) for v in (a, b, joined))
        assert m.found and m.seed_source == "laser"
        assert m.long_m == pytest.approx(t.silhouette_long_m, rel=0.08)
        assert m.short_m < 0.0175  # lateral small, as the pen is
        assert mb.long_px == pytest.approx(m.long_px, abs=1e-3)
        assert mb.short_px == pytest.approx(m.short_px, abs=1e-3)
        assert mj.long_m > 1.4 * t.silhouette_long_m  # without the split: the pen and the bottle


# scenes where the spot falls on white beside something redder than itself (study seeds):
# - a small bottle at 0.50 m in clutter, two markers with red caps lying before it: the spot on
#   the bottle's white label blooms white (little red excess), the caps are redder but nowhere
#   saturated, so the spot is the blooming blob;
# - a white marker with a red cap lying on a wooden table at 0.30 m: the spot at the marker's
#   lower edge is no brighter than the marker's lit top (no bright blob), the wood is red enough
#   to flood the red test, and the glossy cap saturates red in a glint along its edge; the spot
#   is the one isolated cluster of red pixels whose red saturates
WHITE_SPOTS = [("Small bottle", 0.50, "clutter", 1296000848), ("Marker", 0.30, "textured", 1951994812)]


@pytest.mark.parametrize("backend", ["portable", "opencv"])
@pytest.mark.parametrize("name,distance,condition,seed", WHITE_SPOTS, ids=[w[0] for w in WHITE_SPOTS])
def test_the_spot_on_white_is_not_the_red_beside_it(backend, name, distance, condition, seed):
    trial = _study_frames(name, distance, condition, seed=seed)
    v = cvs.Vision(CAM, backend=backend)
    for f in trial.frames:
        m = v.measure(f.image, f.truth.distance_m)
        assert m.seed_source == "laser"
        assert np.hypot(m.seed_px[0] - f.truth.laser_px[0], m.seed_px[1] - f.truth.laser_px[1]) < 4.0


@pytest.mark.parametrize("backend", ["portable", "opencv"])
def test_a_small_bottle_before_a_high_contrast_texture_is_found(backend):
    # a 3 x 7 cm bottle at 0.50 m before a brick-patterned wall on a check tablecloth: the wall's
    # texture sets a threshold (about 470) over the bottle's own outline, and the ring of the
    # face's gradient around the spot reaches past its sides into the bricks; its lower quartile
    # is the bottle's face, and the retry there finds it
    trial = _study_frames("Very small bottle", 0.50, "textured", seed=264772692, n=4)
    v = cvs.Vision(CAM, backend=backend)
    ms = [v.measure(f.image, f.truth.distance_m) for f in trial.frames]
    assert all(m.found for m in ms)
    sil_s = np.median([f.truth.silhouette_short_m for f in trial.frames])
    assert np.median([m.short_m for m in ms]) == pytest.approx(sil_s, rel=0.15)
    assert _grasp_of(v, trial) == "TS"


@pytest.mark.parametrize("backend", ["portable", "opencv"])
def test_a_face_split_by_the_spots_halo_is_one_face(backend):
    # a matchbox 3.6 x 5.3 cm lying at 0.50 m in dim light, the spot near the edge between its
    # label and its side: the halo's edge ring cuts the face under it in pieces, none holding
    # three of the eight points around the spot; together they hold five, and as one face they
    # give the box (not the 1.7 x 2.5 cm piece a single one is)
    trial = _study_frames("Matchbox", 0.50, "dim", seed=124607912, n=4)
    v = cvs.Vision(CAM, backend=backend)
    f = trial.frames[1]
    m = v.measure(f.image, f.truth.distance_m)
    assert m.found and m.seed_source == "laser"
    assert m.short_m == pytest.approx(f.truth.silhouette_short_m, rel=0.12)
    assert m.long_m == pytest.approx(f.truth.silhouette_long_m, rel=0.10)


# study trials (trial_seed(0, ...)) of small lying objects on the textured table whose face leaked
# through the texture's edges into the table: the region under the spot reached the frame border
LEAKED = [("Rubber 1", 0.50, 2860517787, "B"), ("Pen", 0.30, 1110773609, "LS")]


@pytest.mark.parametrize("backend", ["portable", "opencv"])
@pytest.mark.parametrize("name,distance,seed,grasp", LEAKED, ids=[x[0] for x in LEAKED])
def test_a_face_leaked_into_the_texture_is_found_at_twice_the_threshold(backend, name, distance, seed, grasp):
    # a 1 x 1.5 cm rubber at 0.50 m on a gingham cloth (about 18 x 13 px, most of them the spot's
    # halo) and a 1 x 13 cm pen at 0.30 m on a wood-grain table: at the threshold the texture sets
    # (about 75 and 80), the region under the spot was the table itself, reaching the frame
    # border (58 x 11 cm for the rubber, 34 x 4 cm for the pen); at twice that threshold the
    # texture's edges are gone and the object's own outline is not
    trial = _study_frames(name, distance, "textured", seed=seed, n=4)
    v = cvs.Vision(CAM, backend=backend)
    ms = [v.measure(f.image, f.truth.distance_m) for f in trial.frames]
    assert all(m.found and m.seed_source == "laser" and not m.truncated for m in ms)
    assert all(m.edge_threshold > 2.0 * v.config.vision.edge_threshold_min for m in ms)
    sil_l = np.median([f.truth.silhouette_long_m for f in trial.frames])
    assert np.median([m.long_m for m in ms]) == pytest.approx(sil_l, rel=0.10)
    assert _grasp_of(v, trial) == grasp


@pytest.mark.parametrize("backend", ["portable", "opencv"])
@pytest.mark.parametrize("threshold", [72.0, 96.0])
def test_a_narrow_face_split_in_two_by_the_halo_is_one_face(backend, threshold):
    # the embedded self-test's spray can (6 x 12 cm at 0.45 m, 160 x 120): its face is hardly
    # wider than the spot's halo, and at a threshold that leaves the halo's ring closed the ring
    # cuts the face into an upper and a lower piece, three and four of the eight points around the
    # spot; each about the size of the halo, they are one face (the upper one alone was 7 cm long)
    import json
    from pathlib import Path

    import cv2

    root = Path(__file__).parent / "data" / "embedded"
    profile = next(p for p in json.loads((root / "manifest.json").read_text())["profiles"] if p["name"] == "160x120")
    frame = next(f for f in profile["frames"] if f["id"] == "spray_can")
    c = profile["camera"]
    cam = cvs.Camera(width=profile["width"], height=profile["height"], fx=c["fx"], fy=c["fy"], cx=c["cx"], cy=c["cy"])
    v = cvs.Vision(cam, config={"vision": {"edge_threshold_min": threshold}}, backend=backend)
    m = v.measure(cv2.imread(str(root / frame["file"])), frame["distance_m"])
    assert m.found and m.seed_source == "laser" and m.edge_threshold == threshold
    assert m.short_m == pytest.approx(frame["short_m"], rel=0.10)
    assert m.long_m == pytest.approx(frame["long_m"], rel=0.05)


# plain-ground clutter whose region holds the target's neighbours though its outline is nearly
# convex (solidity 0.85 to 0.95, where merged_region says nothing): the target's parts are right,
# the region is half as wide again or reaches far above them (study seeds, held-out set)
# - an apple 7 cm at 0.50 m, a pen lying beside it and a ball beyond the pen (the region 21 cm wide);
# - a spray can 6 x 12 cm at 0.50 m, a box standing behind it and to its left (11 cm wide);
# - a pen box 3 x 16 cm lying at 0.50 m before two cans standing behind it (9 cm tall).
def _each_frame_sized_as_its_silhouette(trial, v, rel, rel_long=None):
    """Each frame measured from the laser spot, S within `rel` of its silhouette and L within
    `rel_long` (`rel` when not given)."""
    ms = []
    for f in trial.frames:
        m = v.measure(f.image, f.truth.distance_m)
        assert m.found and m.seed_source == "laser"
        assert m.short_m == pytest.approx(f.truth.silhouette_short_m, rel=rel)
        assert m.long_m == pytest.approx(f.truth.silhouette_long_m, rel=rel if rel_long is None else rel_long)
        ms.append(m)
    return ms



OVERGROWN = [("Apple", 0.50, 2884092223, "TM"), ("Spray can", 0.50, 91491614, "PS"),
             ("Pen box 1", 0.50, 2475791224, "LM")]


@pytest.mark.parametrize("backend", ["portable", "opencv"])
@pytest.mark.parametrize("name,distance,seed,grasp", OVERGROWN, ids=[x[0] for x in OVERGROWN])
def test_neighbours_joined_through_the_edge_band_are_cut_off_on_a_plain_ground(backend, name, distance, seed,
                                                                               grasp):
    trial = _study_frames(name, distance, "clutter", seed=seed, n=4)
    v = cvs.Vision(CAM, backend=backend)
    for m in _each_frame_sized_as_its_silhouette(trial, v, rel=0.10):
        assert m.edge_threshold == v.config.vision.edge_threshold_min  # a plain ground
    assert _grasp_of(v, trial) == grasp


@pytest.mark.parametrize("backend", ["portable", "opencv"])
def test_a_box_seen_on_its_corner_keeps_both_side_panels(backend):
    # the light bulb box 5.4 x 6.3 cm at 0.30 m on a plain table, turned so that three panels face
    # the camera: the spot on the middle one, each side panel alone leaves the parts' union far
    # from convex (its own top face, or the middle panel's corner, missing) and joins with its top
    # face as a pair; without them the region, three panels wide, looks overgrown and only the
    # middle panel is measured (S 3.3 cm on the study trial's ten frames)
    trial = _study_frames("Light bulb box", 0.30, "plain", seed=1306250303, n=4)
    _each_frame_sized_as_its_silhouette(trial, cvs.Vision(CAM, backend=backend), rel=0.10)


@pytest.mark.parametrize("backend", ["portable", "opencv"])
def test_a_jar_keeps_its_lid_when_the_lid_is_close_above_it(backend):
    # a jam jar 6.7 x 8.9 cm at 0.30 m on a textured table: its lid, 11 px above the shoulder,
    # lies within the rows the parts' union tolerates, so it was taken for a part beside the jar
    # and left out by solidity (0.875); centred above the union it is the jar's own (7.8 cm tall)
    trial = _study_frames("Jam jar", 0.30, "textured", seed=2450374684, n=4)
    v = cvs.Vision(CAM, backend=backend)
    ms = [v.measure(f.image, f.truth.distance_m) for f in trial.frames]
    assert all(m.found and m.seed_source == "laser" for m in ms)
    for m, f in zip(ms, trial.frames):
        assert m.long_m == pytest.approx(f.truth.silhouette_long_m, rel=0.08)


def _each_frame_a_small_target(trial, v, rel_long, short_low):
    """Each frame measured from the laser spot, clear of the frame border, L within `rel_long` of
    its silhouette and S between `short_low` and 1.15 times it (a rubber's few pixels across are
    much of them edge band)."""
    ms = []
    for f in trial.frames:
        m = v.measure(f.image, f.truth.distance_m)
        assert m.found and m.seed_source == "laser" and not m.truncated
        assert m.long_m == pytest.approx(f.truth.silhouette_long_m, rel=rel_long)
        assert short_low * f.truth.silhouette_short_m < m.short_m < 1.15 * f.truth.silhouette_short_m
        ms.append(m)
    return ms


@pytest.mark.parametrize("backend", ["portable", "opencv"])
def test_a_target_as_small_as_the_halo_is_not_traded_for_a_retry_that_leaked(backend):
    # a rubber 1.3 x 1.5 cm at 0.50 m on marble under a brick wall (study seed): the wall sets a
    # threshold of about 230, where the rubber's outline (18 px) closes and is no longer than the
    # spot's halo; the retry at the threshold of the face around the spot ran through the marble's
    # veins into the frame border (30 x 59 cm, the palmar large grasp). The first region stands.
    trial = _study_frames("Rubber 1", 0.50, "textured", seed=741786462, n=4)
    v = cvs.Vision(CAM, backend=backend)
    for m in _each_frame_a_small_target(trial, v, rel_long=0.15, short_low=0.6):
        assert m.edge_threshold > 4 * v.config.vision.edge_threshold_min  # the first attempt's
    assert _grasp_of(v, trial) == "B"


@pytest.mark.parametrize("backend", ["portable", "opencv"])
def test_a_face_the_halo_cut_into_pieces_is_found_beyond_its_ring(backend):
    # a rubber 1.5 x 3.0 cm at 0.30 m on a plain table, a lying can beside it (study seed): the
    # halo's ring (24 px across) cuts the rubber's face (58 px long) into its blue ends and white
    # band, and the spot sits near its side, so that of the 8 points just outside the ring three
    # fall on the table and the rest on edge pixels or on pieces holding two each. With no face,
    # the region was the rubber joined to the can (2.3 x 15 cm, the lateral medium grasp). A little
    # further out along each ray the pieces hold more points than the table: they are the face.
    trial = _study_frames("Rubber 2", 0.30, "clutter", seed=2884892088, n=4)
    v = cvs.Vision(CAM, backend=backend)
    for m in _each_frame_a_small_target(trial, v, rel_long=0.10, short_low=0.7):
        assert m.edge_threshold == pytest.approx(v.config.vision.edge_threshold_min)  # no retry
    assert _grasp_of(v, trial) == "B"


@pytest.mark.parametrize("backend", ["portable", "opencv"])
def test_a_face_too_small_for_its_region_is_retried(backend):
    # the same rubber beside a dark box standing on the table (another seed): in some frames the spot's face
    # is the white band alone, the blue ends joined to the table through a gap in the outline, and
    # the region is the rubber, the box and the pocket of table between them closed by the edge
    # band (8.6 x 15.6 cm, the palmar medium grasp); the band is under 1 % of it, too small a base
    # to cut the region down to the parts. The retry at 2.5 times the threshold finds the rubber
    # alone (about 2100 px of 39000), and is kept.
    trial = _study_frames("Rubber 2", 0.30, "clutter", seed=3836784031, n=8)
    v = cvs.Vision(CAM, backend=backend)
    _each_frame_a_small_target(trial, v, rel_long=0.10, short_low=0.7)
    assert _grasp_of(v, trial) == "B"


@pytest.mark.parametrize("backend", ["portable", "opencv"])
def test_a_faceless_retry_that_finds_one_object_is_kept_without_a_face(backend):
    # a felt-tip pen 1.1 x 11.5 cm lying at 0.50 m on a pale check tablecloth (study seed): 13 px
    # thick, it is edge band through and through at any threshold. In three of the first four
    # frames the check's faint lines enclosed the table beside the pen at the first threshold
    # (S 4.7 to 5.3 cm, the lateral large grasp); at 2.5 times the pen alone remains, still
    # faceless but one object that fills its box, and is kept.
    trial = _study_frames("Felt-tip pen 1", 0.50, "textured", seed=2303277464, n=4)
    v = cvs.Vision(CAM, backend=backend)
    ms = _each_frame_sized_as_its_silhouette(trial, v, rel=0.15, rel_long=0.05)
    assert not any(m.truncated for m in ms)
    assert _grasp_of(v, trial) == "LS"


@pytest.mark.parametrize("backend", ["portable", "opencv"])
def test_a_faceless_spot_on_a_region_that_does_not_fill_its_box_is_retried(backend):
    # a felt-tip pen 2.5 x 11.4 cm lying at 0.50 m before two bottles standing behind it (study
    # seed): the spot is in the pen's edge band, and the fill joined the pen to the bottles, a
    # convex region (14 x 20 cm) that fills 0.8 of its box. At 2.5 times the threshold the pen
    # has a face of its own; its grey cap is lost there (8 of 11.4 cm), the lateral grasp is right
    trial = _study_frames("Felt-tip pen 2", 0.50, "clutter", seed=645745431, n=4)
    v = cvs.Vision(CAM, backend=backend)
    for f in trial.frames:
        m = v.measure(f.image, f.truth.distance_m)
        assert m.found and m.seed_source == "laser"
        assert m.edge_threshold == pytest.approx(2.5 * v.config.vision.edge_threshold_min, rel=0.05)
        assert m.short_m < 1.1 * f.truth.silhouette_short_m
        assert 0.6 * f.truth.silhouette_long_m < m.long_m < 1.1 * f.truth.silhouette_long_m
    assert _grasp_of(v, trial) == "LM"


@pytest.mark.parametrize("backend", ["portable", "opencv"])
def test_a_target_leaked_into_the_table_in_front_is_cut_at_its_base(backend):
    # a rubber 1 x 1.5 cm at 0.30 m on a maze-patterned cloth (study seed): the cloth's grey
    # lines have the rubber's shade, its lower outline has gaps, and in most frames the region
    # under the spot is the rubber and the cloth in front of it down to the frame's bottom row
    # (about 10 x 34 cm, the palmar large grasp). With the lens' height above the table known,
    # the rows below the rubber's base are the table nearer than the ranger's echo: the region is
    # cut where it spreads beside the base, and the rubber is what lies above.
    trial = _study_frames("Rubber 1", 0.30, "textured", seed=46263656, n=10)
    v, blind, pairs = _with_and_without_rig(trial, backend)
    leaked = 0
    for m, b in pairs:
        assert m.found and m.seed_source == "laser" and not m.truncated
        assert m.long_m < 0.045 and m.short_m < 0.03  # the rubber, perhaps with a sliver of cloth
        if b.found and b.long_m > 0.20:
            leaked += 1
            assert b.truncated  # the cloth runs to the frame's border
    assert leaked >= 5  # without the table's geometry most frames are the cloth
    assert _grasp_of(v, trial) == "B"
    # ... and the median then leaves out the frames at the border (its whole frames are the rubber)
    assert _grasp_of(blind, trial) == "B"


@pytest.mark.parametrize("backend", ["portable", "opencv"])
def test_a_target_joined_to_the_object_behind_it_is_cut_below_that_object(backend):
    # a rubber 1.5 x 3 cm at 0.50 m in clutter (study seed): the can and the board standing behind
    # it rise over its top, and their outlines meet the rubber's, so the region under the spot is
    # the rubber and both of them (about 10 x 13 cm, the palmar large grasp). Above the spot the
    # region widens abruptly from the rubber's 18 px to the others' width: it is cut there, and the
    # rubber is what lies below.
    trial = _study_frames("Rubber 2", 0.50, "clutter", seed=580289074, n=10)
    v, blind, pairs = _with_and_without_rig(trial, backend)
    rubber = 0
    for m, b in pairs:
        assert m.found and m.seed_source == "laser" and not m.truncated
        assert m.long_m < 0.8 * b.long_m  # never more than without the cut
        rubber += 0.025 < m.long_m < 0.04 and m.short_m < 0.02
        assert b.found and b.long_m > 0.10  # without the table's geometry: the rubber and the others
    # in a few frames the rubber is also joined to the box lying beside it, which no row cut parts
    assert rubber >= 7
    assert _grasp_of(v, trial) == "B"
    assert _grasp_of(blind, trial) != "B"


def _with_and_without_bar(trial, backend):
    """Rig engines with and without the bar stage: (bar, no_bar, pairs)."""
    h = sim.Rig().camera_height_m
    return _two_engines(trial, backend, {"camera_height_m": h}, {"camera_height_m": h, "bar_tracking": False})


@pytest.mark.parametrize("backend", ["portable", "opencv"])
def test_a_two_coloured_pen_is_followed_along_its_outline_past_its_colour_change(backend):
    # a pen 1 x 13 cm at 0.50 m in clutter (study seed), blue cap and black barrel: the edge
    # between the colours closes the barrel under the spot into a region of its own, 7.7 cm long
    # (the 3-digit small grasp). Its two long edges run on across the colour change to the cap's
    # end: the bar is the whole pen.
    trial = _study_frames("Pen", 0.50, "clutter", seed=1680939124, n=10)
    v, off, pairs = _with_and_without_bar(trial, backend)
    whole = 0
    for m, b in pairs:
        assert m.found and b.found and m.seed_source == "laser"
        assert m.long_m >= b.long_m - 1e-6  # never shorter than the region
        whole += 0.12 < m.long_m < 0.14 and m.short_m < 0.015 and b.long_m < 0.09
    # in one frame the spot is on the box beside the pen: no bar, the region stands
    assert whole >= 8
    assert _grasp_of(v, trial) == "LS"
    assert _grasp_of(off, trial) == "TS"


@pytest.mark.parametrize("backend", ["portable", "opencv"])
def test_a_pen_joined_to_the_box_behind_it_is_measured_as_the_bar_it_is(backend):
    # a felt-tip pen 1 x 11.5 cm at 0.50 m in clutter (study seed): in half the frames its region
    # runs into the box standing behind it (4.6 x 28 cm, the lateral large grasp). The pen's own
    # edges stop at its ends, and its bottom edge lies on the table at the ranger's depth.
    trial = _study_frames("Felt-tip pen 1", 0.50, "clutter", seed=1913650943, n=10)
    v, off, pairs = _with_and_without_bar(trial, backend)
    joined = 0
    for m, b in pairs:
        assert m.found and b.found
        assert 0.105 < m.long_m < 0.125 and m.short_m < 0.015
        joined += b.long_m > 0.2
    assert joined >= 4
    assert _grasp_of(v, trial) == "LS"
    assert _grasp_of(off, trial) == "LL"


@pytest.mark.parametrize("backend", ["portable", "opencv"])
def test_a_pen_whose_region_leaked_into_a_marble_table_is_measured_as_its_bar(backend):
    # a felt-tip pen 1 x 11.5 cm at 0.50 m on a textured ground (study seed), grey cap and blue
    # barrel: the cap's outline is faint against the pale marble, and in some frames the region
    # leaks through it and spreads around the pen (2.2 x 13-15 cm, the lateral medium grasp).
    # The pen's own edges stop at its ends: a region thicker than the bar and 1.1 to 1.5 times as
    # long is the bar with the ground around it. A region hardly longer than the bar is left alone.
    trial = _study_frames("Felt-tip pen 1", 0.50, "textured", seed=1211108328, n=10)
    v, off, pairs = _with_and_without_bar(trial, backend)
    leaked = 0
    for m, b in pairs:
        assert m.found and b.found
        if b.short_m > 0.018 and b.long_m > 0.125:
            leaked += 1
            assert m.short_m < 0.012 and 0.105 < m.long_m < 0.12
        else:
            assert (m.short_m, m.long_m) == (b.short_m, b.long_m)
    assert leaked >= 3
    assert _grasp_of(v, trial) == "LS"


@pytest.mark.parametrize("backend", ["portable", "opencv"])
def test_a_sliver_of_a_pens_edge_under_the_spot_gives_way_to_the_pen(backend):
    # a pen 1 x 13 cm at 0.30 m on marble (study seed), the spot aimed at its bottom edge: the
    # region under it is a sliver of the edge band, 1-2.5 cm long and compact (the 2-digit
    # grasp). The pen's two edges stop at both its ends, and the sliver is thinner than the bar
    # they make: the bar is the target. (The cloth's lines beside a rubber go on past their ends.)
    trial = _study_frames("Pen", 0.30, "textured", seed=1564466707, n=10)
    v, off, pairs = _with_and_without_bar(trial, backend)
    sliver = 0
    for m, b in pairs:
        assert m.found and b.found
        if b.long_m < 0.03 and m.long_m > b.long_m + 1e-6:
            sliver += 1
            assert m.short_m < 0.012 and 0.12 < m.long_m < 0.135
    assert sliver >= 4
    assert _grasp_of(v, trial) == "LS"
    assert _grasp_of(off, trial) == "B"


@pytest.mark.parametrize("backend", ["portable", "opencv"])
def test_a_strip_of_the_cloth_joined_under_a_cylinder_is_not_its_base(backend):
    # a cylinder 10 x 18 cm at 0.30 m on a check cloth (study seed): in most frames a column of
    # the cloth 40 px wide, under its 160, joins its region below its base. Taken for the base,
    # its lowest row would put the target at 0.20 m and overrule the right distance (5.8 cm,
    # the palmar small grasp), and its narrow rows would hide the straight sides and the sagging
    # base of a round object, whose S the pinhole at its front surface gives short (8.8 cm). The
    # base is the lowest row a third as wide as the region's widest; the strip is left out of both.
    trial = _study_frames("Cylinder 10x18", 0.30, "textured", seed=478388671, n=10)
    v = cvs.Vision(CAM, config={"vision": {"camera_height_m": sim.Rig().camera_height_m}}, backend=backend)
    corrected = 0
    for f in trial.frames:
        m = v.measure(f.image, f.truth.distance_m)
        assert m.found and not m.distance_from_image
        assert m.distance_m == pytest.approx(f.truth.distance_m)
        assert m.short_m > 0.085
        if m.long_m > 0.2:  # the strip joined
            corrected += 1
            assert m.depth_factor > 1.1 and 0.095 < m.short_m < 0.112
    assert corrected >= 6
    assert _grasp_of(v, trial) == "PL"


@pytest.mark.parametrize("backend", ["portable", "opencv"])
def test_a_compact_object_on_a_check_cloth_is_not_taken_for_a_bar(backend):
    # a Lego brick 3 x 5.5 cm at 0.30 m on a textured ground (study seed): the cloth's lines can
    # carry its top and bottom edges on beyond its sides into a bar (at the ranger's readings, 14
    # to 19 cm long). Its region is compact (less than three times as long as thick): a compact
    # object, measured as it was.
    trial = _study_frames("Lego element", 0.30, "textured", seed=4017441345, n=10)
    v, off, pairs = _with_and_without_bar(trial, backend)
    for m, b in pairs:
        assert m.found and (m.short_m, m.long_m) == (b.short_m, b.long_m)
        assert m.long_m < 0.07
    assert _grasp_of(v, trial) == "TS"


@pytest.mark.parametrize("backend", ["portable", "opencv"])
def test_a_markers_region_stays_when_its_shading_makes_a_thinner_bar_within_it(backend):
    # a marker 2.5 x 11.5 cm at 0.50 m on a plain ground (study seed), lit from above: the edge
    # between its lit top and its shaded flank runs its whole length, and with its bottom edge
    # makes a bar about 1.7 cm thick that is as long as the marker, while the marker's own top
    # outline fades along its white cap. Its region is the marker (2.9 x 11.7 cm): a region
    # thicker than the bar and not much longer is not replaced by it.
    trial = _study_frames("Felt-tip pen 2", 0.50, "plain", seed=3737914313, n=10)
    v, off, pairs = _with_and_without_bar(trial, backend)
    for m, b in pairs:
        assert m.found and (m.short_m, m.long_m) == (b.short_m, b.long_m)
        assert 0.022 < m.short_m < 0.03 and 0.11 < m.long_m < 0.125
    assert _grasp_of(v, trial) == "LM"
