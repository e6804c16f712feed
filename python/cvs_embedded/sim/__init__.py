"""Scene and sensor simulation for the paper's experiment in silico.

* :mod:`.scene` -- pinhole camera, 3-D scene (table, wall, solid objects) and its rendering;
* :mod:`.objects` -- the 18 objects of the paper's Table 2 and further everyday objects;
* :mod:`.sensor` -- optics, auto exposure, Bayer sensor noise, ISP and JPEG;
* :mod:`.ultrasound` -- the SRF04 distance sensor on the same geometry;
* :mod:`.trials` -- the paper's trials: ten frames with tremor, readings and ground truth;
* :mod:`.study` -- the accuracy study of ``cvs-embedded evaluate``.

Pure numpy/OpenCV; it does not need the compiled extension (only the study does).
"""
from .objects import ObjectSpec, all_objects, extra_objects, get_object, table2_objects
from .scene import Intrinsics, Pose, Scene, render
from .sensor import SensorParams, capture
from .trials import CONDITIONS, Frame, FrameTruth, Motion, Rig, Trial, build_scene, simulate_trial
from .ultrasound import SRF04, Echo

__all__ = [
    "CONDITIONS", "Echo", "Frame", "FrameTruth", "Intrinsics", "Motion", "ObjectSpec", "Pose", "Rig", "SRF04",
    "Scene", "SensorParams", "Trial", "all_objects", "build_scene", "capture", "extra_objects", "get_object",
    "render", "simulate_trial", "table2_objects",
]
