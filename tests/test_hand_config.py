"""The grasp lookup table and the [hand_link] section."""
from __future__ import annotations

import pytest

from cvs_embedded.config import ConfigError, default_config, load_config
from cvs_embedded.hand.config import GRASP_NAMES

PALMAR, LATERAL, TRIPOD = ("PL", "PM", "PS"), ("LL", "LM", "LS"), ("TM", "TS")


def total_force(g):
    return sum(default_config().grasps[g].force_pct[:5])


def test_all_nine_grasps_with_six_values_in_range():
    t = default_config().grasps
    assert [e.name for e in t] == list(GRASP_NAMES)
    for e in t:
        assert len(e.preshape_pct) == len(e.force_pct) == 6
        assert all(0 <= v <= 100 for v in e.preshape_pct + e.force_pct)
        assert e.close_mask != 0


def test_neutral_posture_is_sixty_percent():
    assert default_config().grasps.neutral_pct == (60.0,) * 6


def test_forces_follow_the_paper_after_cutkosky():
    # higher forces for palmar than for 2-digit; higher for larger apertures
    assert min(total_force(g) for g in PALMAR) > max(total_force(g) for g in ("B", *TRIPOD))
    for family in (PALMAR, LATERAL, TRIPOD):
        totals = [total_force(g) for g in family]
        assert totals == sorted(totals, reverse=True) and len(set(totals)) == len(totals), family
    assert total_force("TS") > total_force("B")


def test_apertures_follow_the_sizes():
    t = default_config().grasps
    # larger aperture = less flexed fingers (palmar) / less flexed thumb (lateral)
    assert t["PL"].preshape_pct[1] < t["PM"].preshape_pct[1] < t["PS"].preshape_pct[1]
    assert t["LL"].preshape_pct[0] < t["LM"].preshape_pct[0] < t["LS"].preshape_pct[0]
    assert t["TM"].preshape_pct[1] < t["TS"].preshape_pct[1]
    # 2-digit uses thumb and index only
    assert t["B"].close_mask == 0b00011


def test_grasp_lookup_by_name_and_enum_like_objects():
    t = default_config().grasps

    class G:
        def __str__(self):
            return "PM"

    assert t[G()].name == "PM"
    with pytest.raises(ValueError, match="unknown grasp 'XX'"):
        t["XX"]


@pytest.mark.parametrize("override, key, msg", [
    ({"grasps": {"PM": {"force": [10, 10, 10]}}}, "grasps.PM.force", "expected 6 values"),
    ({"grasps": {"PM": {"preshape": [10, 10, 10, 10, 10, 101]}}}, "grasps.PM.preshape[5]", "out of range"),
    ({"grasps": {"PM": {"preshape": [10, 10, "a", 10, 10, 10]}}}, "grasps.PM.preshape[2]", "expected a number"),
    ({"grasps": {"PM": {"force": [0, 0, 0, 0, 0, 50]}}}, "grasps.PM.force", r"close\(\) would do nothing"),
    ({"grasps": {"PM": {"squeeze": 1}}}, "grasps.PM.squeeze", "unknown key"),
    ({"grasps": {"XL": {"force": [1] * 6}}}, "grasps.XL", "unknown key"),
    ({"grasps": {"neutral": 60}}, "grasps.neutral", "expected a list"),
    ({"hand_link": {"retries": -1}}, "hand_link.retries", "out of range"),
    ({"hand_link": {"watchdog_ms": 5}}, "hand_link.watchdog_ms", "at least 10"),
    ({"hand_link": {"timeout_s": 0.6}}, "hand_link.timeout_s", "shorter than"),
    ({"hand_link": {"baud": 9600}}, "hand_link.baud", "unknown key"),
])
def test_bad_values_name_the_key(override, key, msg):
    with pytest.raises(ConfigError, match=msg) as info:
        load_config(override)
    assert info.value.key == key


def test_partial_override_keeps_the_rest():
    cfg = load_config({"grasps": {"B": {"force": [20, 18, 0, 0, 0, 15]}}, "hand_link": {"port": "socket://x:1"}})
    assert cfg.grasps["B"].force_pct[0] == 20 and cfg.grasps["B"].preshape_pct == default_config().grasps["B"].preshape_pct
    assert cfg.hand_link.port == "socket://x:1" and cfg.hand_link.baudrate == 115200
