"""The nine grasps of the paper (Table 1) and the rule table that selects them."""
from __future__ import annotations

import enum
import math
from functools import lru_cache
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .config import Config

__all__ = ["Grasp", "select_grasp", "rule_table", "OPPOSITION"]


class Grasp(str, enum.Enum):
    """A grasp type and aperture size; ``str(Grasp.PM) == "PM"``."""

    PL = "PL"  # palmar large
    PM = "PM"  # palmar medium
    PS = "PS"  # palmar small
    LL = "LL"  # lateral large
    LM = "LM"  # lateral medium
    LS = "LS"  # lateral small
    TM = "TM"  # 3-digit medium
    TS = "TS"  # 3-digit small
    B = "B"    # 2-digit (pinch)

    def __str__(self) -> str:
        return self.value

    @property
    def opposition(self) -> str:
        """'palm', 'side' or 'pad' (the paper's Table 1)."""
        return OPPOSITION[self]

    @property
    def index(self) -> int:
        """Index in the core's enum (PL=0 … B=8)."""
        return _ORDER.index(self)

    @classmethod
    def parse(cls, text: str) -> "Grasp":
        try:
            return cls(text.strip().upper())
        except ValueError:
            raise ValueError(f"unknown grasp {text!r}; expected one of {', '.join(g.value for g in cls)}") from None


_ORDER = [Grasp.PL, Grasp.PM, Grasp.PS, Grasp.LL, Grasp.LM, Grasp.LS, Grasp.TM, Grasp.TS, Grasp.B]
OPPOSITION = {
    Grasp.PL: "palm", Grasp.PM: "palm", Grasp.PS: "palm",
    Grasp.LL: "side", Grasp.LM: "side", Grasp.LS: "side",
    Grasp.TM: "pad", Grasp.TS: "pad", Grasp.B: "pad",
}


def grasp_from_index(i: int) -> Grasp | None:
    return _ORDER[i] if 0 <= i < len(_ORDER) else None


def rule_table(config: "Config | None" = None):
    """The core's RuleTable for a configuration (defaults when None)."""
    from .config import load_config

    cfg = load_config(config)
    return _rule_table_cached(cfg.hand, cfg.rules)


@lru_cache(maxsize=16)
def _rule_table_cached(hand, rules):
    from dataclasses import asdict

    from . import _core

    return _core.RuleTable(**asdict(hand), **asdict(rules))


def _check_size(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TypeError(f"{name} must be a number in metres, got {type(value).__name__}")
    v = float(value)
    if not math.isfinite(v) or v <= 0.0:
        raise ValueError(f"{name} must be a positive finite length in metres, got {value!r}")
    if v > 5.0:
        raise ValueError(f"{name} = {v} m is implausible for a graspable object (expected metres, < 5)")
    return v


def select_grasp(short_m: float, long_m: float, config: "Config | None" = None) -> Grasp:
    """Select the grasp for an object whose short and long axes are ``short_m`` ≤ ``long_m`` metres."""
    from . import _core

    s = _check_size("short_m", short_m)
    l = _check_size("long_m", long_m)
    if s > l:
        raise ValueError(f"short_m ({s}) must not exceed long_m ({l})")
    g = grasp_from_index(_core.select_grasp(rule_table(config), s, l))
    assert g is not None  # positive finite input always selects a grasp
    return g
