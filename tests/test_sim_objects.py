"""The objects: Table 2's sizes and grasps, and a camera-facing silhouette of exactly S x L."""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from cvs_embedded.sim.objects import GRASPS, all_objects, build_object, extra_objects, get_object, table2_objects
from cvs_embedded.sim.scene import Intrinsics, Pose, Scene, render
from cvs_embedded.sim.trials import silhouette_axes

PAPER_CSV = Path(__file__).resolve().parents[1] / "python" / "cvs_embedded" / "sim" / "data" / "table2_objects.csv"


def test_table2_has_the_papers_18_objects_two_per_grasp():
    objs = table2_objects()
    assert len(objs) == 18
    with open(PAPER_CSV, encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    for o, row in zip(objs, rows):
        assert o.grasp == row["grasp"]
        assert o.short_m == pytest.approx(float(row["short_axis_cm"]) / 100)
        assert o.long_m == pytest.approx(float(row["long_axis_cm"]) / 100)
    counts = {g: sum(o.grasp == g for o in objs) for g in GRASPS}
    assert set(counts.values()) == {2}
    assert len({o.key for o in all_objects()}) == len(all_objects())


def test_extra_objects_follow_the_default_rules():
    cvs = pytest.importorskip("cvs_embedded._core")  # noqa: F841  (select_grasp lives in the compiled API)
    from cvs_embedded import select_grasp

    for o in extra_objects():
        assert str(select_grasp(o.short_m, o.long_m)) == o.grasp, o.name


@pytest.mark.parametrize("spec", all_objects(), ids=lambda o: o.key)
def test_camera_facing_silhouette_is_s_by_l(spec):
    # seen from far away (near-orthographic) at mid-height, the silhouette is the back-plane
    # projection of Table 2
    D = 12.0
    f = 300.0 * D / spec.long_m   # the long axis spans about 300 px
    K = Intrinsics(640, 480, f, f, 319.5, 239.5)
    prims = build_object(spec, 2, 0.0, D, 0.0)
    tops = max(p.bound()[0][1] + p.bound()[1] for p in prims)
    vertical = spec.upright or spec.shape in ("cylinder", "cup", "bottle", "spray")
    height = spec.long_m if vertical else spec.short_m
    assert tops >= height * 0.99
    scene = Scene(prims, wall_z_m=40.0, laser=None)
    r = render(scene, Pose.level(height / 2), K, ss=3)
    assert not (r.coverage[0].any() or r.coverage[-1].any() or r.coverage[:, 0].any() or r.coverage[:, -1].any())
    # measured at the distance of the silhouette's widest section (the axis for round objects)
    depth_ref = D + (spec.depth_m / 2 if spec.shape in ("cylinder", "cup", "bottle", "spray", "ball", "pen") else 0.0)
    s, l_ = silhouette_axes(r.coverage, K, depth_ref)
    px = depth_ref / f  # one pixel in metres
    assert s == pytest.approx(spec.short_m, rel=0.02, abs=1.5 * px)
    assert l_ == pytest.approx(spec.long_m, rel=0.02, abs=1.5 * px)
    # the long axis is vertical for standing objects, horizontal for lying ones
    ys, xs = np.nonzero(r.coverage > 0.5)
    if spec.long_m > 1.3 * spec.short_m:
        tall = (ys.max() - ys.min()) > (xs.max() - xs.min())
        assert tall == vertical


def test_objects_stand_on_the_table_with_their_front_at_the_given_distance():
    for spec in table2_objects():
        prims = build_object(spec, 2, 0.0, 0.30, 0.0)
        r = render(Scene(prims, laser=None), Pose.level(0.08), Intrinsics(160, 120, 138.6, 138.6, 79.5, 59.5), ss=1)
        assert r.target_min_depth_m == pytest.approx(0.30, abs=0.004), spec.name
        # it stands on the table: the rows just above the table line under it are the object
        ys, xs = np.nonzero(r.obj_id == 2)
        bottom = ys.max()
        if spec.shape != "ball":  # a ball hides its point of contact
            assert bottom == pytest.approx(59.5 + 0.08 * 138.6 / 0.30, abs=1.5), spec.name


def test_get_object_by_name_or_key_and_unknown_names():
    assert get_object("Tennis ball").key == "tennis-ball"
    assert get_object("big-bottle").grasp == "PM"
    with pytest.raises(ValueError, match="unknown object 'teapot'"):
        get_object("teapot")
