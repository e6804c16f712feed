import csv
from pathlib import Path

import pytest

import cvs_embedded as cvs
from cvs_embedded.config import ConfigError, load_config

DATA = Path(__file__).parent / "data"


def table2():
    with open(DATA / "table2_objects.csv") as fh:
        return list(csv.DictReader(fh))


def test_table2_has_18_objects():
    assert len(table2()) == 18


@pytest.mark.parametrize("row", table2(), ids=lambda r: r["object"])
def test_default_rules_map_table2_objects_to_their_grasp(row):
    s, l = float(row["short_axis_cm"]) / 100, float(row["long_axis_cm"]) / 100
    g = cvs.select_grasp(s, l)
    assert str(g) == row["grasp"]
    assert isinstance(g, cvs.Grasp)


def test_grasp_names_and_opposition():
    assert [str(g) for g in cvs.Grasp] == ["PL", "PM", "PS", "LL", "LM", "LS", "TM", "TS", "B"]
    assert cvs.Grasp.PM.opposition == "palm" and cvs.Grasp.LS.opposition == "side" and cvs.Grasp.B.opposition == "pad"
    assert cvs.Grasp.parse(" pm ") is cvs.Grasp.PM
    with pytest.raises(ValueError, match="unknown grasp"):
        cvs.Grasp.parse("XX")


@pytest.mark.parametrize("s,l,exc,msg", [
    (float("nan"), 0.1, ValueError, "short_m"),
    (0.02, float("inf"), ValueError, "long_m"),
    (-0.01, 0.1, ValueError, "short_m"),
    (0.05, 0.02, ValueError, "must not exceed"),
    ("0.02", 0.1, TypeError, "short_m"),
    (0.02, 12.0, ValueError, "implausible"),
])
def test_select_grasp_rejects_bad_sizes(s, l, exc, msg):
    with pytest.raises(exc, match=msg):
        cvs.select_grasp(s, l)


def test_thresholds_are_fractions_of_hand_geometry():
    cfg = load_config({"hand": {"max_aperture_palmar_m": 0.12}})
    t = cfg.thresholds_m
    assert t["wide_short_m"] == pytest.approx(0.06)
    assert t["palmar_medium_short_m"] == pytest.approx(0.108)
    # a bigger palmar aperture moves a 10 cm wide object from PL to PM
    assert str(cvs.select_grasp(0.10, 0.18)) == "PL"
    assert str(cvs.select_grasp(0.10, 0.18, cfg)) == "PM"


@pytest.mark.parametrize("override,key", [
    ({"rules": {"widest_of_palmar": 0.5}}, "rules.widest_of_palmar"),
    ({"rules": {"palmar_small_of_palmar": 0.95}}, "rules.palmar_medium_of_palmar"),
    ({"rules": {"lateral_medium_of_lateral": 1.2}}, "rules.wide_of_palmar"),
    ({"rules": {"pinch_of_pad": 1.0}}, "rules.large_of_palm"),
    ({"hand": {"palm_width_m": -0.08}}, "hand.palm_width_m"),
    ({"hand": {"palm_width_m": "wide"}}, "hand.palm_width_m"),
    ({"vision": {"open_radius_px": 99}}, "vision.open_radius_px"),
    ({"vision": {"backend": "cuda"}}, "vision.backend"),
    ({"vision": {"laser_enabled": 1}}, "vision.laser_enabled"),
    ({"vision": {"distance_min_m": 2.0, "distance_max_m": 1.0}}, "vision.distance_max_m"),
    ({"visoin": {}}, "visoin"),
])
def test_invalid_configuration_names_the_key(override, key):
    with pytest.raises(ConfigError) as info:
        load_config(override)
    assert info.value.key == key
    assert key in str(info.value)


def test_user_toml_file_overrides_defaults(tmp_path):
    p = tmp_path / "user.toml"
    p.write_text("[vision]\nopen_radius_px = 3\n")
    cfg = load_config(p)
    assert cfg.vision.open_radius_px == 3
    assert cfg.vision.close_radius_px == load_config().vision.close_radius_px
    bad = tmp_path / "bad.toml"
    bad.write_text("[vision\n")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_config(bad)
    with pytest.raises(FileNotFoundError):
        load_config(tmp_path / "missing.toml")
