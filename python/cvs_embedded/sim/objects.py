"""The target objects: the 18 of the paper's Table 2 and further everyday objects, as solids.

The sizes and grasps of Table 2 are read from ``data/table2_objects.csv`` (the paper's numbers,
in cm); this module adds what the paper leaves out: the shape of each object, its depth
(the dimension along the line of sight), colours and acoustic reflectivity. Each object is
built so that its camera-facing silhouette (the paper's "back plane projection") is exactly
S x L: standing cylinders of diameter S and height L for bottles, cans, cups and tins; a sphere of
diameter S for the ball; boxes with a face of S x L towards the camera; pens lying across the view
(a horizontal cylinder of diameter S and length L).

:func:`build_object` places an object on the table with its front (the surface nearest the
camera) at a given Z and its silhouette centred on a given X.
"""
from __future__ import annotations

import csv
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources

import numpy as np

from .geometry import Box, Frustum, Material, Primitive, Sphere, rot_y, rot_z

__all__ = ["ObjectSpec", "table2_objects", "extra_objects", "all_objects", "get_object", "build_object",
           "GRASPS"]

GRASPS = ("PL", "PM", "PS", "LL", "LM", "LS", "TM", "TS", "B")

BGR = tuple[float, float, float]


@dataclass(frozen=True)
class ObjectSpec:
    """One object. ``short_m`` x ``long_m`` is its camera-facing silhouette; ``depth_m`` its size
    along the line of sight; ``grasp`` the grasp it should get (Table 2, or the default rules for
    the extra objects)."""

    name: str
    grasp: str
    short_m: float
    long_m: float
    shape: str                 # cylinder, cup, bottle, spray, box, lego, ball, pen
    depth_m: float
    color: BGR
    accent: BGR = (0.8, 0.8, 0.8)   # label / cap colour
    mass_g: float = 0.0
    source: str = "table2"
    specular: float = 0.12
    shininess: float = 40.0
    upright: bool = False      # boxes: long axis vertical

    @property
    def key(self) -> str:
        return self.name.lower().replace(" ", "-")


# name -> (shape, depth [cm], colour BGR, accent BGR, specular, shininess, upright)
_TABLE2_LOOKS: dict[str, tuple] = {
    "Cylinder|10": ("cylinder", 10.0, (0.15, 0.25, 0.55), (0.75, 0.72, 0.70), 0.25, 60, True),
    "Cylinder|11": ("cylinder", 11.0, (0.45, 0.30, 0.12), (0.15, 0.55, 0.65), 0.25, 60, True),
    "Big cup": ("cup", 8.0, (0.70, 0.68, 0.66), (0.30, 0.18, 0.10), 0.30, 80, True),
    "Big bottle": ("bottle", 8.0, (0.20, 0.45, 0.15), (0.10, 0.70, 0.80), 0.35, 90, True),
    "Spray can": ("spray", 6.0, (0.55, 0.20, 0.10), (0.70, 0.70, 0.70), 0.45, 120, True),
    "Small bottle": ("bottle", 6.0, (0.50, 0.35, 0.10), (0.75, 0.75, 0.75), 0.35, 90, True),
    "Rubber 1": ("box", 2.0, (0.45, 0.50, 0.80), (0.45, 0.50, 0.80), 0.05, 10, False),
    "Rubber 2": ("box", 1.2, (0.60, 0.40, 0.15), (0.80, 0.80, 0.80), 0.05, 10, False),
    "Lego element": ("lego", 3.0, (0.05, 0.55, 0.70), (0.05, 0.55, 0.70), 0.30, 60, False),
    "Very small bottle": ("bottle", 3.0, (0.10, 0.12, 0.40), (0.70, 0.70, 0.70), 0.35, 90, True),
    "Tennis ball": ("ball", 6.0, (0.10, 0.70, 0.55), (0.10, 0.70, 0.55), 0.02, 5, False),
    "Light bulb box": ("box", 9.0, (0.15, 0.40, 0.70), (0.75, 0.75, 0.75), 0.08, 20, False),
    "Felt-tip pen 1": ("pen", 1.0, (0.40, 0.12, 0.08), (0.35, 0.35, 0.35), 0.20, 50, False),
    "Pen": ("pen", 1.0, (0.08, 0.08, 0.08), (0.60, 0.35, 0.10), 0.30, 60, False),
    "Felt-tip pen 2": ("pen", 2.5, (0.10, 0.45, 0.12), (0.70, 0.70, 0.70), 0.20, 50, False),
    "Pen box 1": ("box", 2.0, (0.55, 0.25, 0.12), (0.55, 0.25, 0.12), 0.15, 40, False),
    "Pen box 2": ("box", 2.5, (0.15, 0.45, 0.20), (0.15, 0.45, 0.20), 0.15, 40, False),
    "Plastic box": ("box", 8.0, (0.62, 0.52, 0.35), (0.62, 0.52, 0.35), 0.35, 70, False),
}


@lru_cache(maxsize=1)
def table2_objects() -> tuple[ObjectSpec, ...]:
    """The 18 objects of the paper's Table 2, in the table's order."""
    path = resources.files("cvs_embedded.sim") / "data" / "table2_objects.csv"
    out = []
    with path.open("r", encoding="utf-8") as fh:
        for row in csv.DictReader(fh):
            name = row["object"].strip()
            s_cm = float(row["short_axis_cm"])
            l_cm = float(row["long_axis_cm"])
            look = _TABLE2_LOOKS.get(f"{name}|{s_cm:g}") or _TABLE2_LOOKS[name]
            shape, depth_cm, col, acc, spec, shin, upright = look
            label = name if name != "Cylinder" else f"Cylinder {s_cm:g}x{l_cm:g}"
            out.append(ObjectSpec(label, row["grasp"].strip(), s_cm / 100, l_cm / 100, shape, depth_cm / 100,
                                  col, acc, float(row["mass_g"]), "table2", spec, shin, upright))
    if len(out) != 18:
        raise RuntimeError(f"table2_objects.csv should list 18 objects, found {len(out)}")
    return tuple(out)


@lru_cache(maxsize=1)
def extra_objects() -> tuple[ObjectSpec, ...]:
    """Everyday objects beyond Table 2 (grasps follow the default rules at their nominal size)."""
    return (
        ObjectSpec("Soda can", "PS", 0.066, 0.122, "spray", 0.066, (0.10, 0.08, 0.60), (0.75, 0.75, 0.75),
                   15, "extra", 0.5, 120, True),
        ObjectSpec("Coffee mug", "PM", 0.082, 0.095, "cup", 0.082, (0.65, 0.35, 0.10), (0.2, 0.2, 0.2),
                   300, "extra", 0.3, 80, True),
        ObjectSpec("Jam jar", "PM", 0.075, 0.090, "bottle", 0.075, (0.12, 0.15, 0.45), (0.20, 0.55, 0.75),
                   350, "extra", 0.4, 90, True),
        ObjectSpec("Apple", "TM", 0.075, 0.075, "ball", 0.075, (0.08, 0.35, 0.30), (0.08, 0.35, 0.30),
                   180, "extra", 0.25, 60),
        ObjectSpec("Matchbox", "TS", 0.036, 0.053, "box", 0.015, (0.10, 0.25, 0.65), (0.70, 0.70, 0.70),
                   8, "extra", 0.05, 10),
        ObjectSpec("Phone on edge", "PM", 0.071, 0.146, "box", 0.008, (0.05, 0.05, 0.05), (0.05, 0.05, 0.05),
                   170, "extra", 0.6, 150, True),
        ObjectSpec("Glue stick", "LM", 0.024, 0.090, "pen", 0.024, (0.55, 0.30, 0.10), (0.75, 0.75, 0.75),
                   30, "extra", 0.2, 40),
        ObjectSpec("Marker", "LM", 0.018, 0.135, "pen", 0.018, (0.75, 0.75, 0.72), (0.10, 0.10, 0.50),
                   20, "extra", 0.2, 40),
        ObjectSpec("Book", "LL", 0.032, 0.220, "box", 0.150, (0.20, 0.20, 0.45), (0.20, 0.20, 0.45),
                   400, "extra", 0.05, 10),
    )


def all_objects() -> tuple[ObjectSpec, ...]:
    return table2_objects() + extra_objects()


def get_object(name: str) -> ObjectSpec:
    """An object by name or key (case-insensitive, spaces or dashes)."""
    want = name.lower().replace(" ", "-")
    for o in all_objects():
        if o.key == want or o.name.lower() == name.lower():
            return o
    raise ValueError(f"unknown object {name!r}; expected one of: {', '.join(o.key for o in all_objects())}")


def _mat(spec: ObjectSpec, color: BGR | None = None, bands=(), sonar: float = 0.9, rough: float = 0.04) -> Material:
    return Material(color or spec.color, spec.specular, spec.shininess, tuple(bands), sonar, rough)


def _vertical(r0, r1, h, y0, mat, cap_bottom=True, cap_top=True, z=0.0) -> Frustum:
    return Frustum(mat, np.eye(3), np.array([0.0, y0, z]), 0, r0, r1, h, cap_bottom, cap_top)


def _shape_prims(spec: ObjectSpec) -> tuple[list[Primitive], float]:
    """Primitives in the object frame: base on y = 0, silhouette centred on x = 0, axis (or box
    centre) at z = depth/2 so that the front is at z = 0. Returns (prims, depth)."""
    S, L, D = spec.short_m, spec.long_m, spec.depth_m
    sh = spec.shape
    prims: list[Primitive] = []
    if sh == "cylinder":
        r = S / 2
        band = (1, 0.25 * L, 0.75 * L, spec.accent)
        prims.append(_vertical(r, r, L, 0.0, _mat(spec, bands=[band])))
        depth = S
    elif sh == "cup":
        r = S / 2
        rim = (1, 0.90 * L, L + 1e-3, tuple(c * 0.9 for c in spec.color))
        prims.append(_vertical(r * 0.88, r, L, 0.0, _mat(spec, bands=[rim])))
        # the inside seen over the rim: a dark disc just below the rim
        prims.append(_vertical(r * 0.93, r * 0.93, 1e-3, L - 0.004, _mat(spec, color=tuple(c * 0.35 for c in spec.color))))
        depth = S
    elif sh == "bottle":
        r = S / 2
        rn = max(0.009, 0.3 * r) if S > 0.035 else 0.42 * r
        hb, hs, hn, hc = 0.64 * L, 0.16 * L, 0.13 * L, 0.07 * L
        label = (1, 0.18 * L, 0.52 * L, spec.accent)
        prims.append(_vertical(r, r, hb, 0.0, _mat(spec, bands=[label]), cap_top=False))
        prims.append(_vertical(r, rn, hs, hb, _mat(spec), cap_bottom=False, cap_top=False))
        prims.append(_vertical(rn, rn, hn, hb + hs, _mat(spec), cap_bottom=False, cap_top=False))
        cap = Material(spec.accent, 0.15, 30, (), 0.9, 0.05)
        prims.append(_vertical(rn * 1.15, rn * 1.15, hc, L - hc, cap))
        depth = S
    elif sh == "spray":
        r = S / 2
        hb, hs, hc = 0.78 * L, 0.06 * L, 0.16 * L
        prims.append(_vertical(r, r, hb, 0.0, _mat(spec, bands=[(1, 0.1 * L, 0.2 * L, spec.accent)])))
        prims.append(_vertical(r, 0.85 * r, hs, hb, _mat(spec), cap_bottom=False))
        cap = Material(spec.accent, 0.3, 60, (), 0.9, 0.05)
        prims.append(_vertical(0.82 * r, 0.82 * r, hc, hb + hs, cap))
        depth = S
    elif sh == "ball":
        r = S / 2
        prims.append(Sphere(_mat(spec, rough=0.3, sonar=0.6), np.eye(3), np.array([0.0, r, r]), 0, r))
        depth = S
    elif sh in ("box", "lego"):
        w, h = (S, L) if spec.upright else (L, S)
        body_h = h - (0.0017 if sh == "lego" else 0.0)
        band = ()
        if sh == "box" and spec.accent != spec.color:
            band = ((0, -0.15 * w, 0.15 * w, spec.accent),)
        prims.append(Box(_mat(spec, bands=band), np.eye(3), np.array([0.0, body_h / 2, D / 2]), 0,
                         (w / 2, body_h / 2, D / 2)))
        if sh == "lego":
            nx = max(1, int(round(w / 0.016)))
            nz = max(1, int(round(D / 0.016)))
            for i in range(nx):
                for j in range(nz):
                    x = (i + 0.5) * w / nx - w / 2
                    z = (j + 0.5) * D / nz
                    prims.append(Frustum(_mat(spec), np.eye(3), np.array([x, body_h, z]), 0,
                                         0.0048, 0.0048, 0.0017, False, True))
        depth = D
    elif sh == "pen":
        r = S / 2
        Rz = rot_z(-np.pi / 2)  # local y -> world +x
        body = _mat(spec, bands=[(1, 0.0, 0.3 * L, spec.accent)])
        prims.append(Frustum(body, Rz, np.array([-L / 2, r, r]), 0, r, r, L, True, True))
        depth = S
    else:  # pragma: no cover - guarded by the spec table
        raise ValueError(f"unknown shape {sh!r}")
    if sh in ("cylinder", "cup", "bottle", "spray"):
        for p in prims:  # revolve about a vertical axis at z = S/2: the front is at z = 0
            p.t = p.t + np.array([0.0, 0.0, S / 2])
    return prims, depth


def build_object(spec: ObjectSpec, obj_id: int, x_m: float, front_z_m: float, yaw_rad: float = 0.0) -> list[Primitive]:
    """The object's primitives in the world: front at Z = ``front_z_m`` (before yaw), silhouette
    centred on X = ``x_m``, rotated by ``yaw_rad`` about its vertical centre line."""
    prims, depth = _shape_prims(spec)
    Ry = rot_y(yaw_rad)
    c = np.array([0.0, 0.0, depth / 2])
    T = np.array([x_m, 0.0, front_z_m])
    for p in prims:
        p.R = Ry @ p.R
        p.t = Ry @ (np.asarray(p.t, dtype=np.float64) - c) + c + T
        p.obj_id = obj_id
    return prims


def footprint_radius(spec: ObjectSpec) -> float:
    """Radius of a circle on the table that contains the object (for placing clutter)."""
    prims, depth = _shape_prims(spec)
    w = spec.short_m if spec.upright or spec.shape in ("cylinder", "cup", "bottle", "spray", "ball") else spec.long_m
    return float(np.hypot(w / 2, depth / 2))
