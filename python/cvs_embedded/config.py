"""Configuration: one TOML file of defaults shipped with the package, overridden by the user.

Every section is a frozen dataclass whose fields carry their range in ``metadata``; the loader
rejects unknown keys, wrong types and out-of-range values with a :class:`ConfigError` that names
the key (``rules.wide_of_palmar``), and each section may add cross-field checks in ``check()``.
Further sections register themselves with :func:`register_section`.
"""
from __future__ import annotations

import copy
import dataclasses
import math
import sys
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Callable, Mapping, MutableMapping

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = [
    "ConfigError",
    "Config",
    "HandGeometry",
    "RuleFractions",
    "VisionParams",
    "load_config",
    "default_config",
    "register_section",
    "defaults_path",
]


class ConfigError(ValueError):
    """An invalid configuration value; ``key`` is the dotted name of the offending key."""

    def __init__(self, key: str, message: str):
        super().__init__(f"config key '{key}': {message}")
        self.key = key


def _num(lo: float, hi: float, doc: str = "", *, lo_open: bool = False) -> dict[str, Any]:
    return {"range": (lo, hi), "lo_open": lo_open, "doc": doc}


def _check_value(key: str, f: dataclasses.Field, value: Any) -> Any:
    want = f.type if isinstance(f.type, type) else {"float": float, "int": int, "bool": bool, "str": str}.get(str(f.type))
    if want is bool:
        if not isinstance(value, bool):
            raise ConfigError(key, f"expected true or false, got {value!r}")
        return value
    if want is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(key, f"expected an integer, got {value!r}")
    elif want is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(key, f"expected a number, got {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise ConfigError(key, f"expected a finite number, got {value!r}")
    elif want is str:
        if not isinstance(value, str):
            raise ConfigError(key, f"expected a string, got {value!r}")
        choices = f.metadata.get("choices")
        if choices and value not in choices:
            raise ConfigError(key, f"expected one of {', '.join(map(repr, choices))}, got {value!r}")
        return value
    rng = f.metadata.get("range")
    if rng is not None:
        lo, hi = rng
        low_bad = value <= lo if f.metadata.get("lo_open") else value < lo
        if low_bad or value > hi:
            bracket = "(" if f.metadata.get("lo_open") else "["
            raise ConfigError(key, f"{value!r} is out of range {bracket}{lo}, {hi}]")
    return value


def section_from_table(cls: type, table: Mapping[str, Any], prefix: str) -> Any:
    """Build dataclass ``cls`` from a TOML table, checking keys, types and ranges."""
    if not isinstance(table, Mapping):
        raise ConfigError(prefix, f"expected a table, got {table!r}")
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    kwargs: dict[str, Any] = {}
    for k, v in table.items():
        key = f"{prefix}.{k}"
        if k not in fields:
            raise ConfigError(key, f"unknown key; expected one of: {', '.join(sorted(fields))}")
        kwargs[k] = _check_value(key, fields[k], v)
    obj = cls(**kwargs)
    check = getattr(obj, "check", None)
    if check is not None:
        check(prefix)
    return obj


@dataclass(frozen=True)
class HandGeometry:
    palm_width_m: float = field(default=0.089, metadata=_num(0.02, 0.25, "palm width", lo_open=True))
    max_aperture_palmar_m: float = field(default=0.100, metadata=_num(0.02, 0.25, lo_open=True))
    max_aperture_lateral_m: float = field(default=0.050, metadata=_num(0.005, 0.25, lo_open=True))
    max_aperture_pad_m: float = field(default=0.085, metadata=_num(0.01, 0.25, lo_open=True))


@dataclass(frozen=True)
class RuleFractions:
    large_of_palm: float = field(default=0.90, metadata=_num(0.0, 2.0, lo_open=True))
    wide_of_palmar: float = field(default=0.50, metadata=_num(0.0, 1.5, lo_open=True))
    palmar_small_of_palmar: float = field(default=0.70, metadata=_num(0.0, 1.5, lo_open=True))
    palmar_medium_of_palmar: float = field(default=0.90, metadata=_num(0.0, 1.5, lo_open=True))
    lateral_small_of_lateral: float = field(default=0.35, metadata=_num(0.0, 1.5, lo_open=True))
    lateral_medium_of_lateral: float = field(default=0.60, metadata=_num(0.0, 1.5, lo_open=True))
    pinch_of_pad: float = field(default=0.50, metadata=_num(0.0, 1.5, lo_open=True))
    tripod_small_of_pad: float = field(default=0.47, metadata=_num(0.0, 1.5, lo_open=True))

    def thresholds_m(self, hand: HandGeometry) -> dict[str, float]:
        """The rule thresholds in metres for a hand."""
        return {
            "large_long_m": self.large_of_palm * hand.palm_width_m,
            "pinch_long_m": self.pinch_of_pad * hand.max_aperture_pad_m,
            "tripod_small_short_m": self.tripod_small_of_pad * hand.max_aperture_pad_m,
            "wide_short_m": self.wide_of_palmar * hand.max_aperture_palmar_m,
            "palmar_small_short_m": self.palmar_small_of_palmar * hand.max_aperture_palmar_m,
            "palmar_medium_short_m": self.palmar_medium_of_palmar * hand.max_aperture_palmar_m,
            "lateral_small_short_m": self.lateral_small_of_lateral * hand.max_aperture_lateral_m,
            "lateral_medium_short_m": self.lateral_medium_of_lateral * hand.max_aperture_lateral_m,
        }


def _check_rule_order(rules: RuleFractions, hand: HandGeometry) -> None:
    """Each of the nine grasps must own a non-empty region of the (S, L) plane."""
    t = rules.thresholds_m(hand)
    # (smaller key, larger key, what it protects): thresholds must be strictly increasing.
    chain = [
        ("rules.lateral_small_of_lateral", "lateral_small_short_m",
         "rules.lateral_medium_of_lateral", "lateral_medium_short_m", "LM would be empty"),
        ("rules.lateral_medium_of_lateral", "lateral_medium_short_m",
         "rules.wide_of_palmar", "wide_short_m", "LL would be empty (side and palm thresholds overlap)"),
        ("rules.wide_of_palmar", "wide_short_m",
         "rules.palmar_small_of_palmar", "palmar_small_short_m", "PS would be empty"),
        ("rules.palmar_small_of_palmar", "palmar_small_short_m",
         "rules.palmar_medium_of_palmar", "palmar_medium_short_m", "PM would be empty"),
        ("rules.pinch_of_pad", "pinch_long_m",
         "rules.large_of_palm", "large_long_m", "TS/TM would be empty (pinch and large thresholds overlap)"),
        ("rules.tripod_small_of_pad", "tripod_small_short_m",
         "rules.large_of_palm", "large_long_m", "TM would be empty"),
    ]
    for key_lo, t_lo, key_hi, t_hi, why in chain:
        if not t[t_lo] < t[t_hi]:
            raise ConfigError(
                key_hi,
                f"thresholds unordered: {key_lo} gives {t[t_lo]:.4f} m, which must be below "
                f"{key_hi} = {t[t_hi]:.4f} m ({why})",
            )


_BACKENDS = ("portable", "opencv")


@dataclass(frozen=True)
class VisionParams:
    backend: str = field(default="portable", metadata={"choices": _BACKENDS})
    edge_threshold_min: float = field(default=48.0, metadata=_num(1.0, 2000.0))
    edge_noise_factor: float = field(default=3.0, metadata=_num(0.0, 50.0))
    close_radius_px: int = field(default=1, metadata=_num(0, 8))
    open_radius_px: int = field(default=2, metadata=_num(0, 8))
    min_region_px: int = field(default=24, metadata=_num(1, 1_000_000))
    max_region_fraction: float = field(default=0.85, metadata=_num(0.0, 1.0, lo_open=True))
    seed_search_radius: float = field(default=0.06, metadata=_num(0.0, 1.0))
    cut_object_max_fraction: float = field(default=0.5, metadata=_num(0.0, 1.0))
    extent_profile_fraction: float = field(default=0.12, metadata=_num(0.0, 0.9))
    shadow_rejection: bool = True
    face_refinement: bool = True
    slice_widths: bool = True
    bar_tracking: bool = True
    part_grouping: bool = True
    part_min_solidity: float = field(default=0.9, metadata=_num(0.0, 1.0))
    distance_consensus: bool = True
    shadow_min_ratio: float = field(default=0.15, metadata=_num(0.0, 1.0, lo_open=True))
    shadow_max_ratio: float = field(default=0.92, metadata=_num(0.0, 1.0, lo_open=True))
    shadow_chroma_tolerance: float = field(default=0.035, metadata=_num(0.0, 0.5))
    laser_enabled: bool = True
    laser_min_red: int = field(default=180, metadata=_num(0, 255))
    laser_min_excess: int = field(default=40, metadata=_num(1, 255))
    laser_max_pixels: int = field(default=900, metadata=_num(1, 1_000_000))
    laser_search_fraction: float = field(default=1.0, metadata=_num(0.0, 1.0, lo_open=True))
    subpixel_extents: bool = True
    round_depth_correction: bool = True
    round_sag_fraction: float = field(default=0.5, metadata=_num(0.0, 2.0))
    distance_min_m: float = field(default=0.03, metadata=_num(0.0, 10.0, lo_open=True))
    distance_max_m: float = field(default=3.0, metadata=_num(0.0, 10.0, lo_open=True))
    ranger_parallax: bool = False
    ranger_x_m: float = field(default=0.03, metadata=_num(-0.5, 0.5))
    ranger_y_m: float = field(default=0.0, metadata=_num(-0.5, 0.5))
    ranger_z_m: float = field(default=0.0, metadata=_num(-0.5, 0.5))
    camera_height_m: float = field(default=0.0, metadata=_num(0.0, 2.0))
    base_check_ratio: float = field(default=1.5, metadata=_num(1.0, 10.0, lo_open=True))
    min_valid_frames: int = field(default=3, metadata=_num(1, 256))
    max_runs: int = field(default=0, metadata=_num(0, 100_000_000))

    def check(self, prefix: str) -> None:
        if not self.distance_min_m < self.distance_max_m:
            raise ConfigError(f"{prefix}.distance_max_m",
                              f"{self.distance_max_m} must exceed distance_min_m = {self.distance_min_m}")
        if not self.shadow_min_ratio < self.shadow_max_ratio < 1.0:
            raise ConfigError(f"{prefix}.shadow_max_ratio",
                              f"{self.shadow_max_ratio} must exceed shadow_min_ratio = {self.shadow_min_ratio} "
                              f"and be below 1 (a shadow is darker than its ground)")


# name -> (dataclass, builder); sections are optional in a user file but always present in Config.
_SectionBuilder = Callable[[Mapping[str, Any], str], Any]
_SECTIONS: dict[str, tuple[type, _SectionBuilder]] = {}


def register_section(name: str, cls: type, builder: _SectionBuilder | None = None) -> None:
    """Register a configuration section ``[name]`` parsed into ``cls``.

    ``builder(table, prefix)`` defaults to :func:`section_from_table`; give one for sections
    with nested tables (e.g. one sub-table per grasp).
    """
    _SECTIONS[name] = (cls, builder or (lambda t, p, _c=cls: section_from_table(_c, t, p)))


register_section("hand", HandGeometry)
register_section("rules", RuleFractions)
register_section("vision", VisionParams)


@dataclass(frozen=True)
class Config:
    """A validated configuration: ``cfg.hand``, ``cfg.rules``, ``cfg.vision``, ``cfg.section(name)``."""

    sections: Mapping[str, Any]
    source: str = "<defaults>"

    def section(self, name: str) -> Any:
        return self.sections[name]

    def __getattr__(self, name: str) -> Any:
        sections = object.__getattribute__(self, "sections")
        if name in sections:
            return sections[name]
        raise AttributeError(name)

    @property
    def thresholds_m(self) -> dict[str, float]:
        return self.sections["rules"].thresholds_m(self.sections["hand"])


def defaults_path() -> Path:
    return Path(str(resources.files("cvs_embedded") / "data" / "defaults.toml"))


def _read_toml(path: Path) -> dict[str, Any]:
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise FileNotFoundError(f"configuration file not found: {path}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(str(path), f"not valid TOML: {exc}") from None


def _merge(base: MutableMapping[str, Any], over: Mapping[str, Any]) -> None:
    for k, v in over.items():
        if isinstance(v, Mapping) and isinstance(base.get(k), MutableMapping):
            _merge(base[k], v)
        else:
            base[k] = copy.deepcopy(v)


# Modules that register further sections (imported lazily to avoid import cycles).
# A part of the package that owns a section adds its module here.
_SECTION_MODULES: list[str] = ["cvs_embedded.control.params", "cvs_embedded.hand.config"]


def _load_section_modules() -> None:
    import importlib

    for mod in _SECTION_MODULES:
        importlib.import_module(mod)


def config_from_dict(data: Mapping[str, Any], source: str = "<dict>") -> Config:
    """Validate a full configuration mapping (defaults already merged in)."""
    _load_section_modules()
    for name in data:
        if name not in _SECTIONS:
            raise ConfigError(name, f"unknown section; expected one of: {', '.join(sorted(_SECTIONS))}")
    built: dict[str, Any] = {}
    for name, (cls, builder) in _SECTIONS.items():
        built[name] = builder(data.get(name, {}), name)
    _check_rule_order(built["rules"], built["hand"])
    return Config(sections=built, source=source)


_DEFAULT: Config | None = None


def default_config() -> Config:
    global _DEFAULT
    if _DEFAULT is None:
        _DEFAULT = config_from_dict(_read_toml(defaults_path()), source=str(defaults_path()))
    return _DEFAULT


def load_config(source: str | Path | Mapping[str, Any] | Config | None = None) -> Config:
    """Load the defaults and override them with ``source``: a TOML path, a mapping, or a Config."""
    if source is None:
        return default_config()
    if isinstance(source, Config):
        return source
    data = _read_toml(defaults_path())
    if isinstance(source, Mapping):
        _merge(data, source)
        return config_from_dict(data, source="<dict>")
    path = Path(source)
    _merge(data, _read_toml(path))
    return config_from_dict(data, source=str(path))
