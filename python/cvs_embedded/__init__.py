"""cvs-embedded: the Cognitive Vision System (Došen et al., J NeuroEng Rehabil 2010, 7:42).

    import cvs_embedded as cvs
    cam = cvs.Camera(width=640, height=480, fx=554.3, fy=554.3, cx=319.5, cy=239.5)
    vision = cvs.Vision(cam)
    m = vision.measure(frame_bgr, distance_m)
    d = vision.estimate(frames_bgr, distances_m)
    g = cvs.select_grasp(short_m, long_m)

The vision API is imported on first use, so that pure-Python parts (``cvs_embedded.hand``,
``cvs_embedded.config``) load without the compiled extension.
"""
from __future__ import annotations

from typing import Any

__version__ = "0.1.0"

_LAZY = {
    "Camera": "cvs_embedded.vision",
    "Vision": "cvs_embedded.vision",
    "Measurement": "cvs_embedded.vision",
    "Decision": "cvs_embedded.vision",
    "select_grasp": "cvs_embedded.grasp",
    "Grasp": "cvs_embedded.grasp",
    "load_config": "cvs_embedded.config",
    "default_config": "cvs_embedded.config",
    "Config": "cvs_embedded.config",
    "ConfigError": "cvs_embedded.config",
}

__all__ = sorted(_LAZY) + ["__version__"]


def __getattr__(name: str) -> Any:
    mod = _LAZY.get(name)
    if mod is None:
        raise AttributeError(f"module 'cvs_embedded' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(mod), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
