"""``cvs-embedded classify IMAGE --distance D``: measure one image and select the grasp."""
from __future__ import annotations

import argparse
import json
import math
from importlib import resources
from pathlib import Path

from . import CliError


def _camera_arg(text: str) -> tuple[float, float, float, float]:
    parts = text.split(",")
    if len(parts) != 4:
        raise argparse.ArgumentTypeError(f"expected fx,fy,cx,cy (four numbers), got {text!r}")
    try:
        vals = tuple(float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected fx,fy,cx,cy as numbers, got {text!r}") from None
    if not all(math.isfinite(v) for v in vals) or vals[0] <= 0 or vals[1] <= 0:
        raise argparse.ArgumentTypeError(f"focal lengths must be positive and all values finite, got {text!r}")
    return vals  # type: ignore[return-value]


def _distance_arg(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a distance in metres, got {text!r}") from None
    return v


def example_path() -> Path:
    return Path(str(resources.files("cvs_embedded") / "data" / "examples" / "pen_box_2_0.30m.png"))


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("classify", help="measure the pointed-at object in an image and select the grasp",
                       description="Segment the object under the laser spot, estimate its short and long "
                                   "axes through the pinhole model and select one of the nine grasps.")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("image", nargs="?", help="image file (PNG, JPEG, ...)")
    src.add_argument("--example", action="store_true",
                     help="use the example image shipped with the package (a pen box at 0.30 m)")
    p.add_argument("--distance", type=_distance_arg, help="distance to the object in metres (the ultrasound reading)")
    p.add_argument("--camera", type=_camera_arg, metavar="FX,FY,CX,CY",
                   help="intrinsics in pixels (default: fx = fy = 0.866 * width, principal point at the centre)")
    p.add_argument("--aim", type=lambda t: tuple(float(v) for v in t.split(",")), metavar="X,Y",
                   help="aim point in pixels when there is no laser spot (default: image centre)")
    p.add_argument("--backend", choices=("portable", "opencv"), help="vision backend (default from the configuration)")
    p.add_argument("--config", help="TOML file overriding the defaults")
    p.add_argument("--annotate", metavar="OUT.png", help="write an annotated image like the paper's Fig. 5")
    p.add_argument("--json", action="store_true", help="print machine-readable JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import cv2

    from ..annotate import annotate
    from ..grasp import select_grasp
    from ..vision import Camera, Vision

    if args.example:
        path = example_path()
        distance = args.distance if args.distance is not None else 0.30
    else:
        path = Path(args.image)
        if args.distance is None:
            raise CliError("--distance is required (metres, e.g. --distance 0.30)")
        distance = args.distance
    if not path.exists():
        raise CliError(f"cannot read image {str(path)!r}: no such file")
    frame = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if frame is None:
        raise CliError(f"cannot read image {str(path)!r}: not an image format OpenCV can decode")
    h, w = frame.shape[:2]
    if args.camera:
        fx, fy, cx, cy = args.camera
        cam = Camera(w, h, fx, fy, cx, cy)
    else:
        cam = Camera(w, h, 554.3 * w / 640, 554.3 * w / 640, (w - 1) / 2, (h - 1) / 2)
    vision = Vision(cam, config=args.config, backend=args.backend)
    m = vision.measure(frame, distance, aim=args.aim)
    grasp = select_grasp(m.short_m, max(m.long_m, m.short_m), vision.config) if m.found else None
    if args.annotate:
        out = annotate(frame, m, vision.target_mask(), str(grasp) if grasp else None)
        Path(args.annotate).parent.mkdir(parents=True, exist_ok=True)
        if not cv2.imwrite(str(args.annotate), out):
            raise CliError(f"cannot write {args.annotate!r}")
    if args.json:
        doc = {"image": str(path), "grasp": str(grasp) if grasp else None, **m.to_dict(),
               "backend": vision.backend}
        print(json.dumps(doc, indent=2))
    elif m.found:
        trunc = " (touches the frame border: sizes are lower bounds)" if m.truncated else ""
        print(f"grasp {grasp}  S = {m.short_m * 100:.2f} cm  L = {m.long_m * 100:.2f} cm  "
              f"D = {distance:.3f} m  seed: {m.seed_source}{trunc}")
    else:
        print(f"no object found ({m.reason}); D = {distance:.3f} m  seed: {m.seed_source}")
    if args.annotate and not args.json:
        print(f"annotated image written to {args.annotate}")
    return 0 if m.found else 1
