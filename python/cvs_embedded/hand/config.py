"""Configuration sections of the hand: ``[grasps]`` (the lookup table) and ``[hand_link]``.

The grasp lookup table gives, for each of the nine grasps of the paper (Table 1), the preshape
(six positions, 0 = open … 100 % = fully flexed) and the grasp forces (six values, % of the
~140 N full scale) of the motors, in the order of :data:`~cvs_embedded.hand.protocol.MOTOR_NAMES`:
thumb flexion, index, middle, ring, little, thumb rotation (0 = adducted beside the index,
100 = fully opposed). As in the paper, after Cutkosky's taxonomy, the forces follow the expected
power demand: palmar > lateral > 3-digit > 2-digit, and larger apertures get larger forces.

A finger with force 0 does not take part in the grasp: on ``close()`` it holds its preshape.
The thumb-rotation value is the force limit with which that motor holds its preshape position.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

from .. import config as _config
from ..config import ConfigError, _num, section_from_table
from .protocol import MOTOR_NAMES, N_MOTORS

GRASP_NAMES = ("PL", "PM", "PS", "LL", "LM", "LS", "TM", "TS", "B")


def _six(value: Any, key: str) -> tuple[float, ...]:
    if not isinstance(value, (list, tuple)):
        raise ConfigError(key, f"expected a list of {N_MOTORS} numbers ({', '.join(MOTOR_NAMES)}), got {value!r}")
    if len(value) != N_MOTORS:
        raise ConfigError(key, f"expected {N_MOTORS} values ({', '.join(MOTOR_NAMES)}), got {len(value)}")
    out = []
    for i, v in enumerate(value):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ConfigError(f"{key}[{i}]", f"expected a number in [0, 100] %, got {v!r}")
        if not 0.0 <= v <= 100.0:
            raise ConfigError(f"{key}[{i}]", f"{v!r} is out of range [0, 100] % ({MOTOR_NAMES[i]})")
        out.append(float(v))
    return tuple(out)


@dataclass(frozen=True)
class GraspEntry:
    name: str
    preshape_pct: tuple[float, ...]
    force_pct: tuple[float, ...]

    @property
    def close_mask(self) -> int:
        """Flexor motors (0–4) that close under force control in this grasp."""
        return sum(1 << i for i in range(N_MOTORS - 1) if self.force_pct[i] > 0)


@dataclass(frozen=True)
class GraspTable:
    neutral_pct: tuple[float, ...]
    open_pct: tuple[float, ...]
    entries: Mapping[str, GraspEntry]

    def __getitem__(self, grasp: Any) -> GraspEntry:
        """Look a grasp up by name (``"PM"``) or by anything whose ``str()`` is the name."""
        name = str(grasp)
        name = name.rsplit(".", 1)[-1]  # tolerate enum reprs like "Grasp.PM"
        try:
            return self.entries[name]
        except KeyError:
            raise ValueError(f"unknown grasp {str(grasp)!r}; expected one of: {', '.join(GRASP_NAMES)}") from None

    def __iter__(self):
        return iter(self.entries.values())


def build_grasp_table(table: Mapping[str, Any], prefix: str) -> GraspTable:
    if not isinstance(table, Mapping):
        raise ConfigError(prefix, f"expected a table, got {table!r}")
    allowed = {"neutral", "open", *GRASP_NAMES}
    for k in table:
        if k not in allowed:
            raise ConfigError(f"{prefix}.{k}", f"unknown key; expected one of: {', '.join(['neutral', 'open', *GRASP_NAMES])}")
    for k in ("neutral", "open", *GRASP_NAMES):
        if k not in table:
            raise ConfigError(f"{prefix}.{k}", "missing")
    entries: dict[str, GraspEntry] = {}
    for name in GRASP_NAMES:
        sub = table[name]
        key = f"{prefix}.{name}"
        if not isinstance(sub, Mapping):
            raise ConfigError(key, f"expected a table with preshape and force, got {sub!r}")
        for k in sub:
            if k not in ("preshape", "force"):
                raise ConfigError(f"{key}.{k}", "unknown key; expected one of: force, preshape")
        for k in ("preshape", "force"):
            if k not in sub:
                raise ConfigError(f"{key}.{k}", "missing")
        e = GraspEntry(name, _six(sub["preshape"], f"{key}.preshape"), _six(sub["force"], f"{key}.force"))
        if e.close_mask == 0:
            raise ConfigError(f"{key}.force", "no flexor (motors 0-4) has a force > 0: close() would do nothing")
        entries[name] = e
    return GraspTable(_six(table["neutral"], f"{prefix}.neutral"), _six(table["open"], f"{prefix}.open"), entries)


@dataclass(frozen=True)
class HandLink:
    """``[hand_link]``: how the host talks to the hand."""

    port: str = "/dev/ttyUSB0"
    baudrate: int = field(default=115200, metadata=_num(300, 4_000_000))
    timeout_s: float = field(default=0.1, metadata=_num(0.0, 10.0, lo_open=True))
    retries: int = field(default=3, metadata=_num(0, 20))
    watchdog_ms: int = field(default=500, metadata=_num(0, 60000))
    safe_force_pct: float = field(default=20.0, metadata=_num(0.0, 100.0))
    keepalive: bool = True
    preshape_force_pct: float = field(default=30.0, metadata=_num(0.0, 100.0))
    position_tolerance_pct: float = field(default=2.0, metadata=_num(0.0, 50.0, lo_open=True))
    force_tolerance_pct: float = field(default=3.0, metadata=_num(0.0, 50.0, lo_open=True))
    settle_timeout_s: float = field(default=3.0, metadata=_num(0.0, 60.0, lo_open=True))

    def check(self, prefix: str) -> None:
        if not self.port:
            raise ConfigError(f"{prefix}.port", "must not be empty")
        if 0 < self.watchdog_ms < 10:
            raise ConfigError(f"{prefix}.watchdog_ms", f"{self.watchdog_ms} must be 0 (off) or at least 10 ms")
        if self.watchdog_ms and self.keepalive and self.timeout_s * 1000.0 >= self.watchdog_ms:
            raise ConfigError(f"{prefix}.timeout_s", f"{self.timeout_s} s reply timeout must be shorter than the "
                                                     f"{self.watchdog_ms} ms watchdog")


_config.register_section("grasps", GraspTable, build_grasp_table)
_config.register_section("hand_link", HandLink, lambda t, p: section_from_table(HandLink, t, p))
